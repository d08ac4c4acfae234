//! PNG floor plans: any bytes give a floor or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = lsp_gnn::env::floor::from_png(data, 0.05, 0.15);
});
