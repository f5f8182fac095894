//! Any bytes as a URDF description: parse, validate and, when valid, generate.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    dyngen::fuzzing::run("fuzz.urdf", data);
});
