//! amrl vector maps: any text gives a floor or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = lsp_gnn::env::floor::from_vector_map(text, 0.15, 0.15);
    }
});
