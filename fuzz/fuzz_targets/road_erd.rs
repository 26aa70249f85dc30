#![no_main]
// Fuzz target: see rolltyre::files::fuzz_entries for what it reads.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = rolltyre::files::fuzz_entries::run("road_erd", data);
});
