//! BCICP on two meshes and a pair of maps given as files (0-based, one target per line):
//! `cargo run --release -p asmw-match --example bcicp_maps -- A.off B.off A_B.map B_A.map
//! OUT_A_B.map OUT_B_A.map [iterations]`.

use asmw_descriptor::{lbo_basis, DescriptorConfig, DescriptorKind};
use asmw_match::{bcicp, Basis, BcicpOptions, BcicpShape};

fn read_map(path: &str) -> Vec<usize> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .map(|l| {
            l.trim()
                .parse()
                .unwrap_or_else(|e| panic!("{path}: {l}: {e}"))
        })
        .collect()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 7 {
        eprintln!("usage: bcicp_maps A B A_B.map B_A.map OUT_A_B OUT_B_A [iterations]");
        std::process::exit(2);
    }
    let m1 = asmw_mesh::io::read_mesh(&a[1], &Default::default())
        .unwrap()
        .mesh;
    let m2 = asmw_mesh::io::read_mesh(&a[2], &Default::default())
        .unwrap()
        .mesh;
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let (s1, s2) = (
        lbo_basis(&m1, 50, &cfg).unwrap(),
        lbo_basis(&m2, 50, &cfg).unwrap(),
    );
    let b1 = Basis::new(s1.values(), s1.vectors().as_ref(), s1.mass()).unwrap();
    let b2 = Basis::new(s2.values(), s2.vectors().as_ref(), s2.mass()).unwrap();
    let mut opts = BcicpOptions::default();
    if let Some(i) = a.get(7) {
        opts.iterations = i.parse().unwrap();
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
        &read_map(&a[3]),
        &read_map(&a[4]),
        &opts,
    )
    .unwrap();
    eprintln!("bcicp {:.2} s", t.elapsed().as_secs_f64());
    for (path, m) in [(&a[5], t12), (&a[6], t21)] {
        let s: String = m.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(path, s).unwrap();
    }
}
