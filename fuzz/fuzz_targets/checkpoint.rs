//! The shear checkpoint reader: the first byte chooses between the input as a whole file
//! (header, version, checksum) and the input as a body framed with a valid header (so the
//! CBOR decoder and the state behind it are reached); a body that decodes is rebuilt into a
//! shear cell, which must succeed or say why.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polydem::checkpoint::{decode, frame};
use polydem::shear::checkpoint::{FORMAT, ShearCheckpoint};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let file = if mode & 1 == 0 { rest.to_vec() } else { frame(&FORMAT, rest) };
    let Ok(ck) = decode::<ShearCheckpoint>(Path::new("fuzz.cbor"), &file, &FORMAT) else { return };
    if ck.sim.grains.len() <= 64 {
        let _ = ck.rebuild(&ck.config);
    }
});
