#![no_main]
// Fuzz target: see rolltyre::fuzz for what it reads.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = rolltyre::fuzz::run("road_obj", data);
});
