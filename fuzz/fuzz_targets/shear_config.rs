//! The run configuration reader (`polydem shear --config`, the `[base]` of a study): parse
//! and validate any text; a configuration that validates writes back to one that does.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polydem::shear::ShearConfig;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(c) = ShearConfig::from_toml(text)
        && c.validate().is_ok()
    {
        let back = ShearConfig::from_toml(&c.to_toml()).expect("a valid configuration writes back");
        assert!(back.validate().is_ok());
    }
});
