//! What the behaviours share: the clean test gearbox, the counting allocator and the
//! strongest-line DFT.

use epicycle_params::{Config, StiffnessModel};

/// The paper's gearbox with constant (mean) mesh stiffness, no errors and no gravity.
pub fn clean_config() -> Config {
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Mean;
    c.supports.gravity_m_per_s2 = 0.0;
    for e in [
        &mut c.mesh_error.sun_planet_mesh_um,
        &mut c.mesh_error.ring_planet_mesh_um,
        &mut c.mesh_error.planet_runout_um,
        &mut c.mesh_error.sun_runout_um,
        &mut c.mesh_error.ring_runout_um,
    ] {
        *e = 0.0;
    }
    c
}

/// Counts allocations made on the thread that set `COUNTING`.
struct CountingAlloc;

pub static ALLOCATIONS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
thread_local! {
    pub static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

/// The strongest line of a Hann-windowed DFT on a grid of `df` Hz in [lo, hi] Hz: its
/// frequency [Hz] and amplitude (the amplitude of the sine it stands for).
pub fn strongest_line(sig: &[f64], fs: f64, lo: f64, hi: f64, df: f64) -> (f64, f64) {
    let n = sig.len() as f64;
    let mean = sig.iter().sum::<f64>() / n;
    let w = |i: usize| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n).cos();
    let wsum: f64 = (0..sig.len()).map(w).sum();
    let steps = ((hi - lo) / df).round() as usize;
    (0..=steps)
        .map(|k| {
            let f = lo + df * k as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (i, y) in sig.iter().enumerate() {
                let ph = std::f64::consts::TAU * f * i as f64 / fs;
                re += w(i) * (y - mean) * ph.cos();
                im += w(i) * (y - mean) * ph.sin();
            }
            (f, 2.0 * (re * re + im * im).sqrt() / wsum)
        })
        .fold(
            (0.0, 0.0),
            |best, line| if line.1 > best.1 { line } else { best },
        )
}
