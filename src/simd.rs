//! The widest vector instructions the CPU has, for the hot loops: [`fast`]`(f)` runs `f` compiled
//! for AVX2 (with FMA, BMI1/2, …: x86-64-v3) where the CPU has them and for baseline x86-64
//! (SSE2) elsewhere, chosen at run time (pulp's `Arch`), so one binary runs on any x86-64 CPU.
//! Only what is inlined into `f` is compiled so: the kernels a hot loop calls are
//! `#[inline(always)]`, and so is the closure passed in.
//!
//! The results are the same bit for bit either way. Rust neither fuses a multiply and an add
//! into one rounding nor reorders float arithmetic, so wider registers do the same operations on
//! more values at a time; the sums whose order matters are written out lane by lane in the
//! kernels themselves. [`baseline`] runs code with every `fast` of its thread on baseline
//! instructions, for the tests and benches that compare the two.

use std::cell::Cell;
use std::sync::OnceLock;

thread_local! {
    /// Whether this thread's [`fast`] calls run on baseline instructions (see [`baseline`]).
    static BASELINE: Cell<bool> = const { Cell::new(false) };
}

/// `f()`, compiled for the widest instruction set this CPU has (baseline x86-64 inside
/// [`baseline`]).
#[inline(always)]
pub fn fast<R>(f: impl FnOnce() -> R) -> R {
    if BASELINE.get() {
        pulp::Arch::Scalar.dispatch(f)
    } else {
        arch().dispatch(f)
    }
}

/// The instruction set this CPU offers, detected once.
fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}

/// `f()` with every [`fast`] it calls on this thread run on baseline x86-64 instructions (work
/// it hands to other threads is not: run `f` on a one-thread pool to cover a whole pipeline).
pub fn baseline<R>(f: impl FnOnce() -> R) -> R {
    /// Puts the thread's choice back however `f` ends (a panic included).
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            BASELINE.set(self.0);
        }
    }
    let _restore = Restore(BASELINE.replace(true));
    f()
}

/// Whether this CPU runs [`fast`]'s code on AVX2 (x86-64-v3).
pub fn wide() -> bool {
    !matches!(arch(), pulp::Arch::Scalar)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inside `baseline` its thread's `fast` is baseline, and is itself again after (a panic
    /// too); the value comes back either way.
    #[test]
    fn baseline_is_scoped_to_its_call() {
        assert!(!BASELINE.get());
        assert_eq!(baseline(|| (BASELINE.get(), fast(|| 3 + 4))), (true, 7));
        assert!(!BASELINE.get());
        let caught = std::panic::catch_unwind(|| baseline(|| panic!("inside")));
        assert!(caught.is_err());
        assert!(!BASELINE.get());
        assert_eq!(fast(|| 6 * 7), 42);
    }
}
