//! ROS map_server maps: the input is split at its first NUL byte into YAML text and PGM bytes
//! (no NUL: a fixed valid YAML with the input as the PGM).
#![no_main]
use libfuzzer_sys::fuzz_target;

const YAML: &str = "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

fuzz_target!(|data: &[u8]| {
    let (yaml, pgm) = match data.iter().position(|&b| b == 0) {
        Some(i) => (
            String::from_utf8_lossy(&data[..i]).into_owned(),
            &data[i + 1..],
        ),
        None => (YAML.to_string(), data),
    };
    let _ = lsp_gnn::env::floor::from_ros(pgm, &yaml, 0.15);
});
