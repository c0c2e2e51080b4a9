//! Data parallelism for the pure core: a map over `0..n` spread over the machine's cores, the
//! results in index order (so the outcome is the same on any number of cores). Scoped threads
//! that end before the call returns: no worker outlives it, nothing is shared but `f`.

use std::sync::atomic::{AtomicUsize, Ordering};

thread_local! {
    /// Whether this thread is one of `map_ordered`'s workers.
    static IN_WORKER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `f(0), f(1), …, f(n−1)`, computed on up to as many threads as the machine has cores; each
/// thread takes the next index when it is done with one, so uneven items balance out. Called
/// from inside another `map_ordered`'s `f`, it runs in that worker's thread (the outer map
/// already keeps every core busy).
pub fn map_ordered<T: Send, F: Fn(usize) -> T + Sync>(n: usize, f: F) -> Vec<T> {
    let threads = if IN_WORKER.with(std::cell::Cell::get) {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, std::num::NonZeroUsize::get)
            .min(n)
    };
    if threads <= 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let mut parts: Vec<(usize, T)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    IN_WORKER.with(|w| w.set(true));
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= n {
                            break out;
                        }
                        out.push((i, f(i)));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            // A panic in `f` is a panic of the caller's.
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    parts.sort_by_key(|p| p.0);
    parts.into_iter().map(|p| p.1).collect()
}

/// Bands [`map_row_bands`] cuts its rows into (at most).
const ROW_BANDS: usize = 8;

/// `f` over the rows `0..rows` cut into up to eight bands of consecutive rows (none empty), on
/// all cores as [`map_ordered`]: each band's result, top band first. For work on an image whose
/// rows are independent, put back together in order.
pub fn map_row_bands<T: Send, F: Fn(std::ops::Range<usize>) -> T + Sync>(
    rows: usize,
    f: F,
) -> Vec<T> {
    let band = rows.div_ceil(ROW_BANDS).max(1);
    map_ordered(rows.div_ceil(band), |b| {
        f(b * band..((b + 1) * band).min(rows))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bands cover every row once, in order, none empty, at most eight of them.
    #[test]
    fn row_bands_cover_the_rows_in_order() {
        for rows in [0usize, 1, 7, 8, 9, 131, 1080] {
            let bands = map_row_bands(rows, |r| r);
            assert!(bands.len() <= ROW_BANDS, "{rows}: {} bands", bands.len());
            assert!(bands.iter().all(|b| !b.is_empty()), "{rows}: {bands:?}");
            let all: Vec<usize> = bands.into_iter().flatten().collect();
            assert_eq!(all, (0..rows).collect::<Vec<_>>(), "{rows} rows");
        }
    }

    /// In order, every index once, whatever the cost of each.
    #[test]
    fn ordered_and_complete() {
        let v = map_ordered(37, |i| {
            std::thread::sleep(std::time::Duration::from_micros(((37 - i) * 50) as u64));
            i * i
        });
        assert_eq!(v, (0..37).map(|i| i * i).collect::<Vec<_>>());
        assert!(map_ordered(0, |i| i).is_empty());
        assert_eq!(map_ordered(1, |i| i + 5), vec![5]);
    }

    /// A map inside a map runs in its worker's thread, in order, complete.
    #[test]
    fn nested_maps_stay_in_their_worker() {
        let v = map_ordered(5, |i| {
            let here = std::thread::current().id();
            let inner = map_ordered(4, |j| (std::thread::current().id(), i * 10 + j));
            assert!(inner.iter().all(|(t, _)| *t == here));
            inner.into_iter().map(|p| p.1).sum::<usize>()
        });
        assert_eq!(v, (0..5).map(|i| 40 * i + 6).collect::<Vec<_>>());
    }
}
