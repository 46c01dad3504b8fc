//! No heap allocation per step after warm-up: a counting global allocator (this test
//! binary's own) sees none in `Solver::step` once the buffers have grown.

use isph_tests::solver2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);
static ON: AtomicBool = AtomicBool::new(false);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if ON.load(Ordering::Relaxed) {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as ours.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if ON.load(Ordering::Relaxed) {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as ours.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn allocations_in_steps(
    case: &str,
    sets: &[&str],
    warm: usize,
    steps: usize,
    threads: usize,
) -> usize {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (mut s, _, _) = solver2(case, sets);
        for _ in 0..warm {
            s.step(f64::INFINITY).unwrap();
        }
        COUNT.store(0, Ordering::SeqCst);
        ON.store(true, Ordering::SeqCst);
        for _ in 0..steps {
            s.step(f64::INFINITY).unwrap();
        }
        ON.store(false, Ordering::SeqCst);
        COUNT.load(Ordering::SeqCst)
    })
}

#[test]
fn solver_steps_allocate_nothing_after_warm_up() {
    // A still tank (steady neighbour counts) and the dam break (moving, splashing).
    for (case, sets) in [
        ("hydrostatic_2d.toml", &["particles.d0=0.02"][..]),
        ("dam_break_2d.toml", &["particles.d0=0.02"][..]),
        (
            "dam_break_2d.toml",
            &["particles.d0=0.02", "ppe.preconditioner=\"jacobi\""][..],
        ),
        (
            "dam_break_2d.toml",
            &[
                "particles.d0=0.02",
                "scheme=asai2012",
                "ppe.preconditioner=\"jacobi\"",
            ][..],
        ),
    ] {
        for threads in [1, 2] {
            let n = allocations_in_steps(case, sets, 50, 50, threads);
            println!(
                "{case} {sets:?}, {threads} thread(s): {n} allocations in 50 steps after warm-up"
            );
            assert_eq!(n, 0, "{case} with {threads} threads allocates per step");
        }
    }
}
