//! Fuzz the Abaqus .inp reader: any input gives a mesh or an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(mesh) = gearflex::mesh::abaqus::parse(text, "fuzz.inp") {
            let _ = mesh.validate("fuzz.inp");
        }
    }
});
