//! Fuzz the Gmsh MSH 4.1 reader: any input must give a mesh or an error, never a
//! panic; a mesh that parses must validate or fail with an error, and survive a
//! write/parse round trip.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(mesh) = gearflex::mesh::gmsh::parse(text, "fuzz.msh") {
            if mesh.validate("fuzz.msh").is_ok() {
                let again = gearflex::mesh::gmsh::write(&mesh);
                let back = gearflex::mesh::gmsh::parse(&again, "again.msh").expect("own output parses");
                assert_eq!(back.elements.len(), mesh.elements.len());
            }
        }
    }
});
