//! Writing disjoint parts of one slice from several threads.
//!
//! The grains' world-frame vertices are one flat array in which each grain owns the range
//! given by its slot; the per-grain parallel loop writes each grain's range from the thread
//! that owns the grain. Those ranges never overlap, which the borrow checker cannot see
//! through a chunked iterator over the grains: this wrapper carries the one `unsafe` promise.

/// A slice shared between threads, handing out mutable sub-ranges that the caller keeps
/// disjoint.
pub struct DisjointSlice<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the wrapper only hands out sub-slices through `range`, whose contract requires the
// ranges in use at one time to be disjoint; `T: Send` makes moving their contents safe.
unsafe impl<T: Send> Sync for DisjointSlice<'_, T> {}
unsafe impl<T: Send> Send for DisjointSlice<'_, T> {}

impl<'a, T> DisjointSlice<'a, T> {
    /// Wrap a slice for the duration of one parallel loop.
    pub fn new(s: &'a mut [T]) -> Self {
        Self { ptr: s.as_mut_ptr(), len: s.len(), _life: std::marker::PhantomData }
    }

    /// The sub-slice `start..end`.
    ///
    /// # Safety
    /// No two sub-slices alive at the same time may overlap.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn range(&self, start: usize, end: usize) -> &mut [T] {
        assert!(start <= end && end <= self.len, "range {start}..{end} outside 0..{}", self.len);
        // SAFETY: in bounds (checked above); disjointness is the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}
