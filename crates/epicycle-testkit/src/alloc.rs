//! A counting global allocator for the tests that check that a code path never allocates.
//!
//! The test binary installs it once:
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOC: epicycle_testkit::alloc::CountingAlloc = epicycle_testkit::alloc::CountingAlloc;
//! ```
//!
//! and a test measures a closure with [`count_allocations`]. Only allocations made on the
//! calling thread while the closure runs are counted (the flag and the count are
//! thread-local), so tests running in parallel on other threads do not disturb the count.
//! Every allocation counts, reallocations and zeroed allocations included; deallocations
//! do not. The memory itself comes from [`std::alloc::System`].

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations of a thread inside [`count_allocations`].
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAlloc;

// SAFETY: every call is forwarded unchanged to the system allocator; the bookkeeping only
// touches thread-local cells with constant initialisers (no allocation, no destructor).
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

fn note_allocation() {
    let _ = WATCHING.try_with(|w| {
        if w.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

/// Run `f` and return its result with the number of allocations it made on this thread.
///
/// Panics if [`CountingAlloc`] is not the test binary's global allocator (a probe
/// allocation before `f` must be counted), so that a missing installation cannot pass a
/// test with a count of zero.
pub fn count_allocations<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let outer = WATCHING.with(|w| w.replace(true));
    let before = COUNT.with(|c| c.get());
    drop(std::hint::black_box(Box::new(0u64)));
    let probe = COUNT.with(|c| c.get());
    assert!(
        probe > before,
        "count_allocations needs `#[global_allocator] static A: CountingAlloc = CountingAlloc;` in the test binary"
    );
    let r = f();
    let n = COUNT.with(|c| c.get()) - probe;
    WATCHING.with(|w| w.set(outer));
    (r, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[global_allocator]
    static ALLOC: CountingAlloc = CountingAlloc;

    #[test]
    fn counts_the_allocations_of_the_closure_only() {
        let v: Vec<u8> = Vec::with_capacity(8);
        let ((), n) = count_allocations(|| {
            let a = std::hint::black_box(vec![1u8; 100]);
            let mut b = std::hint::black_box(Vec::<u32>::with_capacity(1));
            b.extend(0..100);
            drop(a);
        });
        assert!(n >= 2, "{n}");
        let (sum, n) = count_allocations(|| (0..100u64).sum::<u64>());
        assert_eq!((sum, n), (4950, 0));
        drop(v);
    }

    #[test]
    fn other_threads_are_not_counted() {
        let ((), n) = count_allocations(|| {
            std::thread::scope(|s| {
                s.spawn(|| drop(std::hint::black_box(vec![0u8; 64])))
                    .join()
                    .unwrap();
            });
        });
        // Spawning a thread allocates on this one; the vector of the other is not counted.
        let ((), spawn_only) = count_allocations(|| {
            std::thread::scope(|s| {
                s.spawn(|| ()).join().unwrap();
            });
        });
        assert_eq!(n, spawn_only);
    }
}
