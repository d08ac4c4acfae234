//! The JSON map format: any text gives a world or an error, never a panic or an abort.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(world) = lsp_gnn::env::map_json::parse(text) {
            let _ = world.validate(0.75);
        }
    }
});
