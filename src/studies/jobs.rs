//! Runs side by side: a study's independent runs shared out to `jobs`
//! workers, each with its own pool of threads, so that runs too small to
//! use every core fill the machine together. Results do not depend on it
//! (a run gives the same numbers on any thread count); runtimes do, since
//! runs beside each other share the memory bandwidth.

use super::StudyError;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Threads of each of `jobs` runs side by side sharing `threads`.
pub fn threads_each(threads: usize, jobs: usize) -> usize {
    (threads / jobs.max(1)).max(1)
}

/// Call `work(k)` for k in 0..count, `jobs` at a time, each inside a rayon
/// pool of `threads_each` threads; workers take the next k as they finish,
/// so list the longest first. Returns the results in k order, or the
/// first error (by k) after the runs under way have finished; no new run
/// starts once one has failed.
pub fn side_by_side<T: Send>(
    count: usize,
    jobs: usize,
    threads_each: usize,
    work: impl Fn(usize) -> Result<T, StudyError> + Sync,
) -> Result<Vec<T>, StudyError> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T, StudyError>>>> =
        Mutex::new((0..count).map(|_| None).collect());
    let failed = std::sync::atomic::AtomicBool::new(false);
    let pool_error: Mutex<Option<StudyError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, count.max(1)) {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(threads_each.max(1))
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        failed.store(true, Ordering::SeqCst);
                        *pool_error.lock().unwrap() = Some(StudyError::Thread(e.to_string()));
                        return;
                    }
                };
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= count || failed.load(Ordering::SeqCst) {
                        return;
                    }
                    let r = pool.install(|| work(k));
                    if r.is_err() {
                        failed.store(true, Ordering::SeqCst);
                    }
                    results.lock().unwrap()[k] = Some(r);
                }
            });
        }
    });
    if let Some(e) = pool_error.into_inner().unwrap() {
        return Err(e);
    }
    let mut out = Vec::with_capacity(count);
    for r in results.into_inner().unwrap() {
        match r {
            Some(Ok(v)) => out.push(v),
            Some(Err(e)) => return Err(e),
            None => {
                return Err(StudyError::Thread(
                    "a run was not started after another failed".into(),
                ))
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_on_their_own_pools() {
        let r = side_by_side(7, 2, 1, |k| Ok((k, rayon::current_num_threads()))).unwrap();
        assert_eq!(r, (0..7).map(|k| (k, 1)).collect::<Vec<_>>());
        let r = side_by_side(3, 1, 2, |k| Ok(k * rayon::current_num_threads())).unwrap();
        assert_eq!(r, vec![0, 2, 4]);
    }

    #[test]
    fn the_first_failure_is_returned() {
        let r = side_by_side(5, 2, 1, |k| {
            if k == 1 {
                Err(StudyError::Thread(format!("run {k}")))
            } else {
                Ok(k)
            }
        });
        assert!(matches!(r, Err(StudyError::Thread(m)) if m == "run 1"));
    }
}
