//! A count of the elementary steps (entries visited, names looked up) that loading and finishing a model take, for
//! the tests that pin load time linear in the model's size by work rather than by the clock
//! (`mjcf/tests_scale.rs`). In test builds a thread-local counter; otherwise [`tick`] compiles to nothing.

#[cfg(test)]
thread_local! {
    static WORK: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Count `n` elementary steps.
#[inline(always)]
pub(crate) fn tick(n: usize) {
    #[cfg(test)]
    WORK.with(|w| w.set(w.get() + n as u64));
    #[cfg(not(test))]
    let _ = n;
}

/// The steps counted on this thread since the last [`reset`].
#[cfg(test)]
pub(crate) fn count() -> u64 {
    WORK.with(|w| w.get())
}

/// Start counting from zero on this thread.
#[cfg(test)]
pub(crate) fn reset() {
    WORK.with(|w| w.set(0));
}
