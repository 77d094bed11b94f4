//! Fuzz target: see `tetraspec_fuzz::checks::colour_csv` for the contract it asserts.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _accepted = tetraspec_fuzz::checks::colour_csv(data);
});
