//! Any bytes as a TOML description: parse, validate and, when valid, generate. Nothing may
//! panic; generation of a valid robot must succeed.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    dyngen::fuzzing::run("fuzz.toml", data);
});
