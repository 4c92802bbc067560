//! `describe_all_with`'s resources: it stops with `Cancelled` when its flag is raised, before or
//! during the work (a flag never raised changes nothing); it refuses a mesh whose plan exceeds
//! the memory limit before any eigensolve, solves fewer operators at once under a tighter limit
//! with the same result, and reports every solved operator.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use asmw_descriptor::{
    describe_all, describe_all_with, Cancel, DescriptorConfig, DescriptorError, DescriptorKind,
    Resources,
};

fn describe_all_cancellable(
    mesh: &asmw_mesh::TriMesh,
    cfgs: &[DescriptorConfig],
    cancel: &Cancel,
) -> Result<Vec<asmw_descriptor::Descriptor>, DescriptorError> {
    let resources = Resources {
        cancel: cancel.clone(),
        ..Resources::default()
    };
    describe_all_with(mesh, cfgs, &resources)
}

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

/// A limit below one solve's estimate is refused before any eigensolve (the refusal takes a
/// small fraction of the describe), with the vertex count and the memory needed in the message.
#[test]
fn a_mesh_over_the_memory_limit_is_refused_before_solving() {
    let mesh = torus();
    let mut cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    cfg.k = 60;
    let t = Instant::now();
    let full = describe_all(&mesh, std::slice::from_ref(&cfg)).expect("describe");
    let whole = t.elapsed();
    let resources = Resources {
        memory_limit: Some(1 << 20),
        ..Resources::default()
    };
    let t = Instant::now();
    let r = describe_all_with(&mesh, std::slice::from_ref(&cfg), &resources);
    let refused = t.elapsed();
    let Err(DescriptorError::Memory(message)) = r else {
        panic!("not refused: {r:?}");
    };
    assert!(
        message.contains(&format!("{} vertices", mesh.vertex_count()))
            && message.contains("for one eigensolve")
            && message.contains("memory limit of 1.0 MiB"),
        "{message}"
    );
    // No eigensolve ran: far less than the 8 solves of the describe.
    assert!(
        refused < whole / 4,
        "refused in {refused:?}, describe {whole:?}"
    );
    assert_eq!(full[0].values.ncols(), 48);
}

/// Under a limit that fits one solve but not two, the operators are solved one at a time: the
/// same values, every operator reported once.
#[test]
fn a_tight_limit_solves_one_at_a_time_with_the_same_result() {
    let mesh = torus();
    let mut cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    cfg.k = 60;
    cfg.threads = 2;
    // Without a limit the two threads solve in a pool (its threads report); under the tight
    // limit the solves run one after another on the calling thread.
    let pooled = Arc::new(AtomicUsize::new(0));
    let in_pool = {
        let pooled = pooled.clone();
        move |_: usize, _: usize| {
            let name = std::thread::current().name().unwrap_or("").to_string();
            if name.starts_with("asmw-solve-") {
                pooled.fetch_add(1, Ordering::Relaxed);
            }
        }
    };
    let free = describe_all_with(
        &mesh,
        std::slice::from_ref(&cfg),
        &Resources {
            progress: Some(Arc::new(in_pool.clone())),
            ..Resources::default()
        },
    )
    .expect("describe");
    assert_eq!(pooled.swap(0, Ordering::Relaxed), 8);
    // The limit between one and two solves: found by refusals (one solve must fit).
    let refuses = |limit: usize| {
        let r = describe_all_with(
            &mesh,
            std::slice::from_ref(&cfg),
            &Resources {
                memory_limit: Some(limit),
                ..Resources::default()
            },
        );
        matches!(r, Err(DescriptorError::Memory(_)))
    };
    let (mut lo, mut hi) = (1usize << 20, 1usize << 34);
    assert!(refuses(lo) && !refuses(hi));
    while hi - lo > 4096 {
        let mid = lo + (hi - lo) / 2;
        if refuses(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let seen = Arc::new(AtomicUsize::new(0));
    let last = Arc::new(AtomicUsize::new(0));
    let progress = {
        let (seen, last) = (seen.clone(), last.clone());
        move |done: usize, total: usize| {
            in_pool(done, total);
            assert_eq!(total, 8);
            seen.fetch_add(1, Ordering::Relaxed);
            last.fetch_max(done, Ordering::Relaxed);
        }
    };
    let tight = describe_all_with(
        &mesh,
        std::slice::from_ref(&cfg),
        &Resources {
            memory_limit: Some(hi),
            progress: Some(Arc::new(progress)),
            ..Resources::default()
        },
    )
    .expect("describe within the limit");
    assert_eq!(tight[0].values, free[0].values);
    assert_eq!(
        (seen.load(Ordering::Relaxed), last.load(Ordering::Relaxed)),
        (8, 8)
    );
    assert_eq!(
        pooled.load(Ordering::Relaxed),
        0,
        "solved in the pool under a one-solve limit"
    );
}
