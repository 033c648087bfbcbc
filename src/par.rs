//! Parallel helpers whose results do not depend on the thread count.
//!
//! Reductions split the data into fixed-size chunks (independent of the
//! number of threads), reduce each chunk serially and combine the chunk
//! results in index order, so 1 and N threads give bit-identical sums.

use rayon::prelude::*;

/// Chunk length of every deterministic reduction.
pub const CHUNK: usize = 2048;

/// Maximum number of chunks reduced without allocation (covers 8 M entries).
const MAX_CHUNKS: usize = 4096;

/// Below this length a reduction runs on the calling thread (waking a
/// second worker costs more than it saves). The chunked summation order is
/// the same either way, so the result does not depend on this choice.
pub const PAR_MIN: usize = 4 * CHUNK;

/// Smallest piece of a parallel loop over particles or rows in the time
/// step. Rayon splits a loop only as far as its workers steal, so a small
/// grain costs little where the work is even; where it is not (the fluid
/// gathered in one part of a cell-sorted tank, walls elsewhere), pieces of
/// 2048-4096 left one thread with the last large piece: on the MPS-Basic
/// dam break (about 10 000 particles, 2 threads) the step outside the
/// pressure solve took 3 % less with 256 than with those, and no more on 1
/// thread (step_profile, 12 interleaved runs of 100 steps). Which thread
/// takes a piece never changes a result (the loops write per element; sums
/// go through this module's fixed chunks).
pub const GRAIN: usize = 256;

/// Deterministic parallel sum of `f(i)` for `i in 0..n`.
pub fn sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = n.div_ceil(CHUNK);
    if n < PAR_MIN {
        let mut s = 0.0;
        for c in 0..chunks {
            s += chunk_sum(c, n, &f);
        }
        return s;
    }
    if chunks > MAX_CHUNKS {
        // Very large problems: allocate the partials (rare, outside CI sizes).
        let partial: Vec<f64> = (0..chunks)
            .into_par_iter()
            .map(|c| chunk_sum(c, n, &f))
            .collect();
        return partial.iter().sum();
    }
    let mut partial = [0.0f64; MAX_CHUNKS];
    partial[..chunks]
        .par_iter_mut()
        .enumerate()
        .for_each(|(c, p)| *p = chunk_sum(c, n, &f));
    let mut s = 0.0;
    for p in &partial[..chunks] {
        s += p;
    }
    s
}

#[inline]
fn chunk_sum(c: usize, n: usize, f: &(impl Fn(usize) -> f64 + Sync)) -> f64 {
    let lo = c * CHUNK;
    let hi = (lo + CHUNK).min(n);
    let mut s = 0.0;
    for i in lo..hi {
        s += f(i);
    }
    s
}

/// Deterministic dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    sum(a.len(), |i| a[i] * b[i])
}

/// Maximum of `f(i)` (exact, so any reduction order gives the same result);
/// NaN propagates.
pub fn max(n: usize, f: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    (0..n).into_par_iter().with_min_len(CHUNK).map(f).reduce(
        || f64::NEG_INFINITY,
        |a, b| {
            if a.is_nan() || b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        },
    )
}

/// Write access to disjoint ranges of one slice from several threads.
///
/// The caller promises that ranges handed out concurrently never overlap
/// (each row of a CSR structure owns `offsets[i]..offsets[i + 1]`).
pub struct DisjointWriter<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: std::marker::PhantomData<&'a mut [T]>,
}

unsafe impl<T: Send> Send for DisjointWriter<'_, T> {}
unsafe impl<T: Send> Sync for DisjointWriter<'_, T> {}

impl<'a, T> DisjointWriter<'a, T> {
    pub fn new(data: &'a mut [T]) -> Self {
        Self {
            ptr: data.as_mut_ptr(),
            len: data.len(),
            _life: std::marker::PhantomData,
        }
    }

    /// # Safety
    /// No two live slices obtained from this writer may overlap.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, range: std::ops::Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.len);
        std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.end - range.start)
    }

    /// The whole slice, to read.
    /// # Safety
    /// Nothing may write any of it while the returned slice lives.
    #[inline(always)]
    pub unsafe fn read(&self) -> &[T] {
        std::slice::from_raw_parts(self.ptr, self.len)
    }

    /// The raw pointer, for kernels that index it themselves.
    #[inline(always)]
    pub fn as_mut_ptr(&self) -> *mut T {
        self.ptr
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards the determinism promise: the same sum on 1 and on 2 threads.
    #[test]
    fn sum_is_bit_identical_across_thread_counts() {
        let v: Vec<f64> = (0..100_003)
            .map(|i| ((i as f64) * 0.37).sin() * 1e3)
            .collect();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let a = one.install(|| dot(&v, &v));
        let b = two.install(|| dot(&v, &v));
        assert_eq!(a.to_bits(), b.to_bits());
        let serial: f64 = v.iter().map(|x| x * x).sum();
        assert!((a - serial).abs() < 1e-9 * serial);
    }

    #[test]
    fn max_propagates_nan() {
        let v = [1.0, f64::NAN, 3.0];
        assert!(max(3, |i| v[i]).is_nan());
        assert_eq!(max(2, |i| [1.0, 5.0][i]), 5.0);
    }
}
