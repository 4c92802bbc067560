//! BCICP on two meshes and a pair of maps given as files (0-based, one target per line):
//! `cargo run --release -p asmw-match --example bcicp_maps -- A.off B.off A_B.map B_A.map
//! OUT_A_B.map OUT_B_A.map [iterations]`. The meshes are read strictly (a mesh that would need
//! repair is refused: repair renumbers vertices, and the maps are in the files' numbering).

use asmw_descriptor::{lbo_basis, DescriptorConfig, DescriptorKind};
use asmw_match::{bcicp, Basis, BcicpOptions, BcicpShape};
use asmw_mesh::RepairOptions;

type Failure = Box<dyn std::error::Error>;

fn read_map(path: &str) -> Result<Vec<usize>, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            l.trim()
                .parse()
                .map_err(|e| format!("{path}, line {}: {l:?}: {e}", i + 1).into())
        })
        .collect()
}

fn run(a: &[String]) -> Result<(), Failure> {
    let read = |p: &str| asmw_mesh::io::read_mesh(p, &RepairOptions::strict()).map(|m| m.mesh);
    let (m1, m2) = (read(&a[1])?, read(&a[2])?);
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let (s1, s2) = (lbo_basis(&m1, 50, &cfg)?, lbo_basis(&m2, 50, &cfg)?);
    let b1 = Basis::new(s1.values(), s1.vectors().as_ref(), s1.mass())?;
    let b2 = Basis::new(s2.values(), s2.vectors().as_ref(), s2.mass())?;
    let mut opts = BcicpOptions::default();
    if let Some(i) = a.get(7) {
        opts.iterations = i.parse().map_err(|e| format!("iterations {i:?}: {e}"))?;
    }
    let t = std::time::Instant::now();
    let (t12, t21) = bcicp(
        &BcicpShape {
            mesh: &m1,
            basis: b1,
        },
        &BcicpShape {
            mesh: &m2,
            basis: b2,
        },
        &read_map(&a[3])?,
        &read_map(&a[4])?,
        &opts,
    )?;
    eprintln!("bcicp {:.2} s", t.elapsed().as_secs_f64());
    for (path, m) in [(&a[5], t12), (&a[6], t21)] {
        let s: String = m.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(path, s).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 7 {
        eprintln!("usage: bcicp_maps A B A_B.map B_A.map OUT_A_B OUT_B_A [iterations]");
        std::process::exit(2);
    }
    if let Err(e) = run(&a) {
        eprintln!("bcicp_maps: error: {e}");
        std::process::exit(2);
    }
}
