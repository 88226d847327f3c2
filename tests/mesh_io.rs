//! Mesh readers and writers (Gmsh MSH 4.1, Abaqus .inp), the generator's
//! named sets, and clear errors on bad input.

use gearflex::error::Error;
use gearflex::fe::assembly::SolidAssembly;
use gearflex::fe::material::Isotropic;
use gearflex::fe::modal::{lowest_modes, to_hz};
use gearflex::mesh::generate::{
    block, seed004_gear_base_radius_m, seed004_gear_body, Resolution, Web,
};
use gearflex::mesh::{abaqus, gmsh, Mesh};
use gearflex::reduction::coupling::{parse_masters, CouplingKind, Master};
use gearflex::reduction::guyan;

fn same_mesh(a: &Mesh, b: &Mesh) {
    assert_eq!(a.nodes.len(), b.nodes.len());
    for (p, q) in a.nodes.iter().zip(&b.nodes) {
        for d in 0..3 {
            assert!(
                (p[d] - q[d]).abs() <= 1e-12 * (1.0 + p[d].abs()),
                "node coordinate {p:?} vs {q:?}"
            );
        }
    }
    assert_eq!(a.elements.len(), b.elements.len());
    for (e, f) in a.elements.iter().zip(&b.elements) {
        assert_eq!(e.kind, f.kind);
        assert_eq!(e.nodes, f.nodes, "element {} node order", e.id);
    }
}

#[test]
fn msh_round_trip_keeps_nodes_elements_and_named_sets() {
    let mesh = seed004_gear_body(
        Web::Thin,
        Resolution {
            n_theta: 12,
            refine: 1,
            quadratic: true,
        },
    )
    .unwrap();
    let text = gmsh::write(&mesh);
    let back = gmsh::parse(&text, "rt.msh").unwrap();
    same_mesh(&mesh, &back);
    for name in ["seat_1", "seat_2", "base_circle", "rim_outer"] {
        assert_eq!(
            mesh.node_sets[name], back.node_sets[name],
            "node set {name}"
        );
    }
    for name in ["shaft", "hub", "web", "rim", "body"] {
        assert_eq!(
            mesh.element_sets[name], back.element_sets[name],
            "element set {name}"
        );
    }
    // tet10 and hex8 blocks too (node permutations of every type)
    for kind in [
        gearflex::fe::element::ElementKind::Tet10,
        gearflex::fe::element::ElementKind::Hex8,
        gearflex::fe::element::ElementKind::Tet4,
    ] {
        let m = block([0.02, 0.01, 0.01], [2, 1, 1], kind).unwrap();
        let b = gmsh::parse(&gmsh::write(&m), "rt.msh").unwrap();
        same_mesh(&m, &b);
        assert_eq!(m.node_sets["x0"], b.node_sets["x0"]);
    }
}

#[test]
fn inp_round_trip_keeps_nodes_elements_and_sets() {
    let mesh = seed004_gear_body(
        Web::Thick,
        Resolution {
            n_theta: 12,
            refine: 1,
            quadratic: true,
        },
    )
    .unwrap();
    let back = abaqus::parse(&abaqus::write(&mesh), "rt.inp").unwrap();
    same_mesh(&mesh, &back);
    assert_eq!(mesh.node_sets["seat_1"], back.node_sets["seat_1"]);
    let m = block(
        [0.02, 0.01, 0.01],
        [2, 1, 1],
        gearflex::fe::element::ElementKind::Tet10,
    )
    .unwrap();
    same_mesh(&m, &abaqus::parse(&abaqus::write(&m), "rt.inp").unwrap());
}

#[test]
fn inp_reader_handles_continuations_generate_and_surface_elements() {
    let text =
        "** comment\n*NODE, NSET=ALL\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n5, 1, 1, 1\n\
                *ELEMENT, TYPE=C3D4, ELSET=SOLID\n10, 1, 2,\n3, 4\n\
                *ELEMENT, TYPE=CPS3, ELSET=FACE\n20, 1, 2, 3\n\
                *NSET, NSET=GEN, GENERATE\n1, 3, 2\n*MATERIAL, NAME=X\n*ELASTIC\n1, 0.3\n";
    let m = abaqus::parse(text, "t.inp").unwrap();
    assert_eq!(m.elements.len(), 1);
    assert_eq!(m.elements[0].nodes, vec![0, 1, 2, 3]);
    assert_eq!(m.node_sets["GEN"], vec![0, 2]);
    assert_eq!(m.node_sets["FACE"], vec![0, 1, 2]);
    assert_eq!(m.node_sets["ALL"].len(), 5);
}

/// The Gmsh-made tet10 pinion (its own node order, permuted on reading) gives
/// CalculiX's frequencies, which CalculiX computed from Gmsh's own .inp export.
#[test]
fn gmsh_made_tet10_mesh_matches_calculix() {
    let mesh = Mesh::load(
        std::path::Path::new("meshes/seed004_pinion_tet10_h4mm.msh"),
        1.0,
    )
    .unwrap();
    assert!(mesh
        .elements
        .iter()
        .all(|e| e.kind == gearflex::fe::element::ElementKind::Tet10));
    for s in ["seat_1", "seat_2", "pinion_rim", "body"] {
        assert!(!mesh.node_set(s).unwrap().is_empty());
    }
    // seat_1 lies on r = 18 mm, z in [-100, -90] mm
    for &n in mesh.node_set("seat_1").unwrap() {
        let p = mesh.nodes[n];
        assert!(((p[0] * p[0] + p[1] * p[1]).sqrt() - 0.018).abs() < 1e-6 && p[2] <= -0.09 + 1e-9);
    }
    let r: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/reference/calculix/ccx_gmsh_pinion.json").unwrap(),
    )
    .unwrap();
    let theirs: Vec<f64> = r["free_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let ours = to_hz(
        &lowest_modes(&asm.stiffness, &asm.mass, theirs.len())
            .unwrap()
            .eigenvalues,
    );
    for k in 6..theirs.len() {
        // C3D10 mass with a 4-point rule in CalculiX vs exact here: < 0.1 %
        assert!(
            ((ours[k] - theirs[k]) / theirs[k]).abs() < 1e-3,
            "mode {k}: {} vs CalculiX {}",
            ours[k],
            theirs[k]
        );
    }
    assert!(ours[..6].iter().all(|f| *f < 1.0));
}

#[test]
fn generator_sets_lie_where_the_issue_puts_them() {
    let mesh = seed004_gear_body(Web::Thin, Resolution::default()).unwrap();
    let rz = |n: usize| {
        let p = mesh.nodes[n];
        ((p[0] * p[0] + p[1] * p[1]).sqrt(), p[2])
    };
    for &n in mesh.node_set("seat_2").unwrap() {
        let (r, z) = rz(n);
        assert!((r - 0.030).abs() < 1e-9 && z >= 0.09 - 1e-9 && z <= 0.1 + 1e-9);
    }
    for &n in mesh.node_set("base_circle").unwrap() {
        assert!((rz(n).0 - seed004_gear_base_radius_m()).abs() < 1e-9);
    }
    assert!((seed004_gear_base_radius_m() - 0.12333).abs() < 1e-5);
    // thin web: 4 mm total thickness at r = 120 mm, 8 mm at r = 45 mm
    let web = &mesh.element_sets["web"];
    let zmax_at = |r0: f64| {
        web.iter()
            .flat_map(|&e| mesh.elements[e].nodes.clone())
            .filter(|&n| (rz(n).0 - r0).abs() < 1e-9)
            .map(|n| rz(n).1)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!((zmax_at(0.120) - 0.002).abs() < 1e-9);
    assert!((zmax_at(0.045) - 0.004).abs() < 1e-9);
}

/// Node order must not matter: renumbering nodes leaves the spectrum (with its
/// six rigid modes and double modes) unchanged.
#[test]
fn renumbered_mesh_has_the_same_free_spectrum() {
    let mesh = seed004_gear_body(
        Web::Thick,
        Resolution {
            n_theta: 16,
            refine: 1,
            quadratic: true,
        },
    )
    .unwrap();
    let n = mesh.nodes.len();
    let perm: Vec<usize> = (0..n).map(|i| (i * 7919) % n).collect(); // 7919 prime, coprime to n
    let mut inv = vec![0; n];
    for (i, &p) in perm.iter().enumerate() {
        inv[p] = i;
    }
    let mut m2 = mesh.clone();
    m2.nodes = (0..n).map(|i| mesh.nodes[perm[i]]).collect();
    for e in &mut m2.elements {
        for q in &mut e.nodes {
            *q = inv[*q];
        }
    }
    let f = |m: &Mesh| {
        let a = SolidAssembly::new(m, &Isotropic::STEEL).unwrap();
        to_hz(&lowest_modes(&a.stiffness, &a.mass, 12).unwrap().eigenvalues)
    };
    let (a, b) = (f(&mesh), f(&m2));
    assert_eq!(a.iter().filter(|x| **x < 1.0).count(), 6);
    assert_eq!(b.iter().filter(|x| **x < 1.0).count(), 6);
    for k in 6..12 {
        assert!(
            ((a[k] - b[k]) / a[k]).abs() < 1e-8,
            "mode {k}: {} vs {}",
            a[k],
            b[k]
        );
    }
}

fn msg(e: Error) -> String {
    e.to_string()
}

#[test]
fn malformed_msh_names_the_line() {
    let good = gmsh::write(
        &block(
            [0.02, 0.01, 0.01],
            [1, 1, 1],
            gearflex::fe::element::ElementKind::Hex8,
        )
        .unwrap(),
    );
    // corrupt a node coordinate
    let lines: Vec<&str> = good.lines().collect();
    let at = lines.iter().position(|l| *l == "$Nodes").unwrap() + 3 + 8; // first coordinate line
    let mut bad: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    bad[at] = "0.0 abc 0.0".into();
    let e = msg(gmsh::parse(&bad.join("\n"), "bad.msh").unwrap_err());
    assert!(e.contains(&format!("bad.msh:{}", at + 1)), "{e}");
    // truncated file
    let cut = &good[..good.len() / 2];
    let e = msg(gmsh::parse(cut, "cut.msh").unwrap_err());
    assert!(e.contains("cut.msh:"), "{e}");
    // binary and old versions
    assert!(
        msg(gmsh::parse("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n", "b.msh").unwrap_err())
            .contains("binary")
    );
    assert!(
        msg(gmsh::parse("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n", "o.msh").unwrap_err())
            .contains("2.2")
    );
    assert!(msg(gmsh::parse("hello\n", "x.msh").unwrap_err()).contains("x.msh:1"));
    // element referencing an undefined node
    let e = msg(gmsh::parse(
        &good
            .replacen("\n1 1 2 4 3 5 6 8 7", "\n1 1 2 4 3 5 6 8 99", 1)
            .replace(" 1 2 4 3 5 6 8 7\n", " 1 2 4 3 5 6 8 99\n"),
        "n.msh",
    )
    .unwrap_err());
    assert!(
        e.contains("n.msh:") && (e.contains("node tag 99") || e.contains("Jacobian")),
        "{e}"
    );
}

#[test]
fn unsupported_element_type_is_named() {
    let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 6 1 6\n3 1 0 6\n1\n2\n3\n4\n5\n6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 1\n0 1 1\n$EndNodes\n\
                $Elements\n1 1 1 1\n3 1 6 1\n1 1 2 3 4 5 6\n$EndElements\n";
    let e = msg(gmsh::parse(text, "p.msh").unwrap_err());
    assert!(
        e.contains("p.msh:") && e.contains("type 6") && e.contains("prism"),
        "{e}"
    );
    let inp = "*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=C3D6, ELSET=E\n1, 1, 1, 1, 1, 1, 1\n";
    let e = msg(abaqus::parse(inp, "p.inp").unwrap_err());
    assert!(e.contains("p.inp:3") && e.contains("C3D6"), "{e}");
}

#[test]
fn missing_physical_group_lists_the_ones_there_are() {
    let mesh = seed004_gear_body(
        Web::Thick,
        Resolution {
            n_theta: 8,
            refine: 1,
            quadratic: false,
        },
    )
    .unwrap();
    let e = msg(Master::on_set(&mesh, "B", "seat_9", CouplingKind::Rbe2).unwrap_err());
    assert!(
        e.contains("seat_9") && e.contains("seat_1") && e.contains("base_circle"),
        "{e}"
    );
}

#[test]
fn inverted_element_is_named_with_its_jacobian() {
    let mut mesh = block(
        [0.02, 0.01, 0.01],
        [2, 1, 1],
        gearflex::fe::element::ElementKind::Hex8,
    )
    .unwrap();
    let e = &mut mesh.elements[1];
    e.nodes.swap(0, 1);
    e.nodes.swap(2, 3);
    e.nodes.swap(4, 5);
    e.nodes.swap(6, 7);
    let text = gmsh::write(&mesh);
    let m = gmsh::parse(&text, "inv.msh").unwrap();
    let err = msg(m.validate("inv.msh").unwrap_err());
    assert!(
        err.contains("element 2") && err.contains("Jacobian") && err.contains("-"),
        "{err}"
    );
    assert!(SolidAssembly::new(&m, &Isotropic::STEEL).is_err());
}

#[test]
fn empty_or_unrestraining_master_sets_are_refused() {
    let mesh = seed004_gear_body(
        Web::Thick,
        Resolution {
            n_theta: 8,
            refine: 1,
            quadratic: false,
        },
    )
    .unwrap();
    let asm = SolidAssembly::new(&mesh, &Isotropic::STEEL).unwrap();
    let e = msg(guyan(&asm, &mesh, &[]).unwrap_err());
    assert!(e.contains("empty"), "{e}");
    assert!(msg(parse_masters(&mesh, "").unwrap_err()).contains("empty"));
    let mut m = Master::on_set(&mesh, "O2", "base_circle", CouplingKind::Rbe2).unwrap();
    m.nodes.clear();
    assert!(msg(guyan(&asm, &mesh, &[m]).unwrap_err()).contains("empty"));
    // only RBE3 masters: the body stays free
    let r3 = Master::on_set(&mesh, "O2", "base_circle", CouplingKind::Rbe3).unwrap();
    let e = msg(guyan(&asm, &mesh, &[r3]).unwrap_err());
    assert!(e.contains("unrestrained") && e.contains("rbe2"), "{e}");
    // one RBE2 master on a single node leaves rotations free
    let single = Master {
        name: "P".into(),
        position_m: mesh.nodes[0],
        kind: CouplingKind::Rbe2,
        nodes: vec![0],
    };
    let e = msg(guyan(&asm, &mesh, &[single]).unwrap_err());
    assert!(
        e.contains("not restrained") || e.contains("not positive definite"),
        "{e}"
    );
    // bad master specs
    assert!(msg(parse_masters(&mesh, "B:rbe7:seat_1").unwrap_err()).contains("rbe7"));
    assert!(msg(parse_masters(&mesh, "B:rbe2").unwrap_err()).contains("NAME:rbe2|rbe3:SET"));
    let ok = parse_masters(&mesh, "B:rbe2:seat_1@0,0,-0.095,O:rbe3:rim_outer").unwrap();
    assert_eq!(ok.len(), 2);
    assert_eq!(ok[0].position_m, [0.0, 0.0, -0.095]);
}

/// The committed gear meshes are what the generator makes (no drift).
#[test]
fn committed_gear_meshes_match_the_generator() {
    for (file, web) in [
        ("meshes/seed004_gear_thick_hex20_nt36.msh", Web::Thick),
        ("meshes/seed004_gear_thin_hex20_nt36.msh", Web::Thin),
    ] {
        let m = Mesh::load(std::path::Path::new(file), 1.0).unwrap();
        let g = seed004_gear_body(web, Resolution::default()).unwrap();
        same_mesh(&g, &m);
        for s in ["seat_1", "seat_2", "base_circle", "rim_outer"] {
            assert_eq!(g.node_sets[s], m.node_sets[s], "{file}: {s}");
        }
    }
}

/// Inputs the fuzzer found (tests/fuzz_regressions): they must parse or fail
/// cleanly, and a mesh that parses and validates must survive a round trip.
#[test]
fn fuzz_regressions_round_trip() {
    for entry in std::fs::read_dir("tests/fuzz_regressions").unwrap() {
        let p = entry.unwrap().path();
        let text = String::from_utf8_lossy(&std::fs::read(&p).unwrap()).to_string();
        let name = p.display().to_string();
        let parsed = if name.ends_with(".inp") {
            abaqus::parse(&text, &name)
        } else {
            gmsh::parse(&text, &name)
        };
        if let Ok(m) = parsed {
            if m.validate(&name).is_ok() && name.ends_with(".msh") {
                let back = gmsh::parse(&gmsh::write(&m), "again.msh").unwrap();
                assert_eq!(back.elements.len(), m.elements.len(), "{name}");
                assert_eq!(back.node_sets.get("x0"), m.node_sets.get("x0"), "{name}");
            }
        }
    }
}

/// `*INCLUDE` is followed from the deck's directory (an included file's errors name
/// that file and its line); a deck parsed from text alone refuses the include instead
/// of skipping it; an element id given twice is refused in `.inp` and `.msh`.
#[test]
fn inp_includes_are_followed_and_duplicate_element_ids_refused() {
    let dir = std::env::temp_dir().join(format!("gearflex_inp_include_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let nodes = "*NODE, NSET=ALL\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n";
    std::fs::write(dir.join("parts/nodes.inp"), nodes).unwrap();
    let main = "** deck\n*INCLUDE, INPUT=parts/nodes.inp\n*ELEMENT, TYPE=C3D4, ELSET=SOLID\n10, 1, 2, 3, 4\n";
    std::fs::write(dir.join("main.inp"), main).unwrap();
    let m = Mesh::load(&dir.join("main.inp"), 1.0).unwrap();
    assert_eq!((m.nodes.len(), m.elements.len()), (4, 1));
    assert_eq!(m.node_sets["ALL"].len(), 4);
    // an error inside the included file names it
    std::fs::write(
        dir.join("parts/nodes.inp"),
        nodes.replace("0, 1, 0", "0, x, 0"),
    )
    .unwrap();
    let e = msg(Mesh::load(&dir.join("main.inp"), 1.0).unwrap_err());
    assert!(e.contains("nodes.inp:4"), "{e}");
    // a missing include names the including line
    std::fs::write(
        dir.join("main.inp"),
        main.replace("parts/nodes.inp", "parts/none.inp"),
    )
    .unwrap();
    let e = msg(Mesh::load(&dir.join("main.inp"), 1.0).unwrap_err());
    assert!(e.contains("main.inp:2") && e.contains("none.inp"), "{e}");
    // from text alone: refused, not skipped
    let e = msg(abaqus::parse(main, "t.inp").unwrap_err());
    assert!(e.contains("t.inp:2") && e.contains("INCLUDE"), "{e}");
    // a duplicate element id
    let dup = format!("{nodes}*ELEMENT, TYPE=C3D4\n10, 1, 2, 3, 4\n10, 1, 2, 4, 3\n");
    let e = msg(abaqus::parse(&dup, "d.inp").unwrap_err());
    assert!(
        e.contains("d.inp:8") && e.contains("element 10 defined twice"),
        "{e}"
    );
    let good = gmsh::write(
        &block(
            [0.02, 0.01, 0.01],
            [2, 1, 1],
            gearflex::fe::element::ElementKind::Hex8,
        )
        .unwrap(),
    );
    let lines: Vec<&str> = good.lines().collect();
    let at = lines.iter().position(|l| *l == "$Elements").unwrap() + 3; // first element line
    let mut bad: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let first_tag = bad[at].split_whitespace().next().unwrap().to_string();
    let rest: Vec<String> = bad[at + 1]
        .split_whitespace()
        .skip(1)
        .map(String::from)
        .collect();
    bad[at + 1] = format!("{first_tag} {}", rest.join(" "));
    let e = msg(gmsh::parse(&bad.join("\n"), "d.msh").unwrap_err());
    assert!(e.contains("d.msh:") && e.contains("defined twice"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
