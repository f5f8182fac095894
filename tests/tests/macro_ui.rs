//! The `robot!` macro as users meet it: compile-fail cases with their exact messages
//! (tests/ui/fail/*.stderr) and programs that compile and check the expansion against the
//! reference interpreter (tests/ui/pass). Re-bless with `TRYBUILD=overwrite`.

#[test]
fn robot_macro_ui() {
    // Paths in robot!() resolve against DYNGEN_MANIFEST_DIR when it is set; trybuild builds
    // the cases in its own project directory, so point it at tests/ui.
    // SAFETY: this test binary runs this one test, so no other thread reads the environment.
    unsafe {
        std::env::set_var(
            "DYNGEN_MANIFEST_DIR",
            concat!(env!("CARGO_MANIFEST_DIR"), "/ui"),
        );
    }
    let t = trybuild::TestCases::new();
    t.compile_fail("ui/fail/*.rs");
    t.pass("ui/pass/*.rs");
}
