//! What the orchestrator needs to know of the target, apart from SIMD (which is
//! [`super::simd`]'s): whether it has threads, and the clock of
//! [`StageTimes`](super::StageTimes): `std::time::Instant`, except on
//! wasm32-unknown-unknown, which has no clock (`Instant::now` panics there): there
//! every stage time is zero, and a front end times whole frames with its own clock
//! (the browser's `performance.now()`). The pixels never depend on either.
//!
//! Its `target_arch = "wasm32"` conditions are about the clock and the threads,
//! not SIMD: outside [`super::simd`], this is the only code in `render` that
//! depends on the target.

use std::time::Duration;

/// Whether a thread pool can be built: not on wasm32 without threads (rayon's
/// global pool runs its work on the calling thread there).
pub(super) const THREADS: bool =
    !cfg!(all(target_arch = "wasm32", not(target_feature = "atomics")));

/// A point in time, or nothing where the target has no clock.
#[derive(Clone, Copy, Debug)]
pub(super) struct Clock(
    #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))] std::time::Instant,
);

impl Clock {
    pub(super) fn now() -> Clock {
        Clock(
            #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
            std::time::Instant::now(),
        )
    }

    pub(super) fn elapsed(&self) -> Duration {
        Clock::now() - *self
    }
}

impl std::ops::Sub for Clock {
    type Output = Duration;

    fn sub(self, earlier: Clock) -> Duration {
        #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
        return self.0.duration_since(earlier.0);
        #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
        {
            let _ = earlier;
            Duration::ZERO
        }
    }
}
