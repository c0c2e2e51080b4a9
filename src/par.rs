//! Data parallelism for the pure core: a map over `0..n` spread over the machine's cores, the
//! results in index order (so the outcome is the same on any number of cores). The work runs on
//! rayon's pool of one thread a core, started once for the process (starting threads for every
//! call cost their start and left each new thread's heap to be faulted in again, on a Rome
//! frame about ten calls); nothing is shared but `f`, and a call returns when all its items are
//! done.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f(0), f(1), …, f(n−1)`, computed on the machine's cores (rayon's pool, whose workers live
/// as long as the process: no thread is started per call). One job a core takes the next index
/// whenever it is done with one, in index order, so uneven items balance out (put the largest
/// first and no core is left with a large one at the end); a map inside another's `f` shares
/// the same cores.
pub fn map_ordered<T: Send, F: Fn(usize) -> T + Sync>(n: usize, f: F) -> Vec<T> {
    let jobs = rayon::current_num_threads().min(n);
    if jobs <= 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, T)>> = Mutex::new(Vec::with_capacity(n));
    rayon::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|_| {
                let mut mine = Vec::new();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    mine.push((i, f(i)));
                }
                // A poisoned lock only means another job panicked: the scope re-raises that.
                done.lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .extend(mine);
            });
        }
    });
    let mut parts = done
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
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

    /// A map inside a map (on the same cores), in order, complete.
    #[test]
    fn nested_maps_in_order() {
        let v = map_ordered(5, |i| {
            let inner = map_ordered(4, |j| i * 10 + j);
            assert_eq!(inner, (0..4).map(|j| i * 10 + j).collect::<Vec<_>>());
            inner.into_iter().sum::<usize>()
        });
        assert_eq!(v, (0..5).map(|i| 40 * i + 6).collect::<Vec<_>>());
    }
}
