//! `describe_all_cancellable` stops with `Cancelled` when its flag is raised, before or during
//! the work, and a flag never raised changes nothing.

use std::time::Duration;

use asmw_descriptor::{
    describe_all, describe_all_cancellable, Cancel, DescriptorConfig, DescriptorError,
    DescriptorKind,
};

fn torus() -> asmw_mesh::TriMesh {
    asmw_mesh::primitives::torus(2.0, 0.7, 48, 24).expect("torus")
}

#[test]
fn a_raised_flag_stops_before_any_work() {
    let mesh = torus();
    let cancel = Cancel::new();
    cancel.cancel();
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let r = describe_all_cancellable(&mesh, &[cfg], &cancel);
    assert!(matches!(r, Err(DescriptorError::Cancelled)), "{r:?}");
    assert_eq!(DescriptorError::Cancelled.to_string(), "cancelled");
}

#[test]
fn a_flag_never_raised_gives_the_same_descriptor() {
    let mesh = torus();
    let mut cfg = DescriptorConfig::new(DescriptorKind::Hks);
    cfg.k = 40;
    let a = describe_all(&mesh, std::slice::from_ref(&cfg)).expect("describe");
    let b = describe_all_cancellable(&mesh, &[cfg], &Cancel::new()).expect("describe");
    assert_eq!(a[0].values, b[0].values);
}

/// Raised from another thread while DEP's passes run (seconds on 2,562 vertices): the call
/// returns `Cancelled` instead of a descriptor.
#[test]
fn a_flag_raised_during_the_work_stops_it() {
    let mesh = asmw_mesh::primitives::icosphere(4, 1.0).expect("sphere");
    let mut cfg = DescriptorConfig::new(DescriptorKind::Dep);
    cfg.k = 60;
    let cancel = Cancel::new();
    let raiser = {
        let cancel = cancel.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(100));
            cancel.cancel();
        })
    };
    let r = describe_all_cancellable(&mesh, &[cfg], &cancel);
    raiser.join().expect("raiser");
    assert!(matches!(r, Err(DescriptorError::Cancelled)), "{r:?}");
}
