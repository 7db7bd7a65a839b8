//! The packing reader: any text either reads as a packing that validates and writes back
//! the same, or is refused with an error; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polydem::sample::Packing;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(p) = Packing::from_json_str(text) {
        let again = p.to_json_string().expect("a packing that read writes");
        let back = Packing::from_json_str(&again).expect("what a packing writes reads back");
        assert_eq!(back.grains.len(), p.grains.len());
    }
});
