//! The time step allocates nothing: a counting global allocator (this test binary's own) counts
//! the allocations of `Stepper::step` after the first step, which must be zero — on the modal
//! and the Green's-function paths, frictionless and with road normals, friction and a free wheel.
//! Preparation and the first step may allocate (scratch, the first factorisations).

use rolltyre::scenario::Scenario;
use rolltyre::contact::simulate::Simulation;
use rolltyre::contact::stepper::Stepper;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations over steps 2..=n of a prepared run (one thread: `main` runs the cases one
/// at a time), and the fewest and most points in contact over those steps.
fn allocations_after_the_first_step(sets: &[&str], steps: usize) -> (usize, usize, usize) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let sim = Simulation::prepare(Scenario::default_with(&sets).unwrap()).unwrap();
    let mut stepper = Stepper::new(&sim);
    stepper.step(1, false).unwrap();
    ALLOCATIONS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    let (mut lo, mut hi) = (usize::MAX, 0);
    for n in 2..=steps {
        match stepper.step(n, false) {
            Ok(r) => {
                lo = lo.min(r.points_in_contact);
                hi = hi.max(r.points_in_contact);
            }
            Err(e) => panic!("step {n}: {e}"),
        }
    }
    COUNTING.store(false, Ordering::SeqCst);
    (ALLOCATIONS.load(Ordering::SeqCst), lo, hi)
}

const BUMP: &str = "road={ spacing_m = 0.001, lead_in_m = 0.2, section = [{ kind = \"cosine_bump\", height_m = 0.002, length_m = 0.05 }, { kind = \"flat\", length_m = 10.0 }] }";

fn main() {
    // Over a bump (points enter and leave contact: the Newton cache misses), 0.06 s at 20 kHz
    // (1 m at the default 60 km/h, the bump 0.2 m in).
    let cases: [(&str, Vec<&str>); 6] = [
        ("default scenario, modal path", vec!["duration_s=0.06"]),
        ("bump, modal path", vec!["duration_s=0.06", BUMP]),
        ("bump, Green's-function path", vec!["duration_s=0.06", BUMP, "solver=\"green\""]),
        (
            "bump, road normals, friction, free wheel",
            vec!["duration_s=0.06", BUMP, "contact.normal=\"road\"", "contact.friction.mu=0.8", "wheel.spin=\"free\""],
        ),
        ("bump, quarter car", vec!["duration_s=0.06", BUMP, "hub.kind=\"quarter_car\""]),
        (
            "bump, quarter car, road normals, friction, free wheel",
            vec!["duration_s=0.06", BUMP, "hub.kind=\"quarter_car\"", "contact.normal=\"road\"", "contact.friction.mu=0.8", "wheel.spin=\"free\""],
        ),
    ];
    let mut failed = Vec::new();
    for (name, sets) in cases {
        let (n, lo, hi) = allocations_after_the_first_step(&sets, 1200);
        println!("alloc: {name}: {n} allocations in steps 2..=1200 (expected 0), {lo}–{hi} points in contact");
        // Over the bump the active set must change (else the Newton cache is never missed).
        if n != 0 || (name.starts_with("bump") && lo == hi) {
            failed.push(name);
        }
    }
    if !failed.is_empty() {
        eprintln!("alloc: the time step allocated in: {}", failed.join(", "));
        std::process::exit(1);
    }
}
