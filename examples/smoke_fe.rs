use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::material::Isotropic;
use gearflex::fe::modal::{lowest_modes, to_hz};
use gearflex::mesh::generate::{seed004_gear_body, Resolution, Web};
use gearflex::reduction::{craig_bampton, guyan, CouplingKind, Master};
fn main() {
    for web in [Web::Thick, Web::Thin] {
        let t0 = std::time::Instant::now();
        let mesh = seed004_gear_body(web, Resolution::default()).unwrap();
        let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
        println!("{:?}: {} nodes {} elems {} dof, vol {:.4e} m3 mass {:.3} kg, asm {:?}", web, mesh.nodes.len(), mesh.elements.len(), mesh.ndof(), mesh.volume_m3().unwrap(), 7800.0*mesh.volume_m3().unwrap(), t0.elapsed());
        let t0 = std::time::Instant::now();
        let modes = lowest_modes(&asm.stiffness, &asm.mass, 16).unwrap();
        println!("free modes {:?} in {:?}", to_hz(&modes.eigenvalues).iter().map(|f| (f*10.0).round()/10.0).collect::<Vec<_>>(), t0.elapsed());
        let masters = vec![
            Master::on_set(&mesh, "B2_1", "seat_1", CouplingKind::Rbe2).unwrap(),
            Master::on_set(&mesh, "B2_2", "seat_2", CouplingKind::Rbe2).unwrap(),
            Master::on_set(&mesh, "O2", "base_circle", CouplingKind::Rbe3).unwrap(),
        ];
        let t0 = std::time::Instant::now();
        let g = guyan(&asm, &mesh, &masters).unwrap();
        println!("guyan in {:?}: free {:?}", t0.elapsed(), g.frequencies_hz().unwrap().iter().map(|f| (f*10.0).round()/10.0).collect::<Vec<_>>());
        let t0 = std::time::Instant::now();
        let cb = craig_bampton(&asm, &mesh, &masters, 10).unwrap();
        println!("cb in {:?}: fixed {:?}\n free {:?}", t0.elapsed(), cb.fixed_interface_hz.iter().map(|f| f.round()).collect::<Vec<_>>(), cb.frequencies_hz().unwrap().iter().map(|f| (f*10.0).round()/10.0).collect::<Vec<_>>());
    }
}
