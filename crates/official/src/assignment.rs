//! Maximum-weight assignment between the rows and columns of a small weight matrix: the
//! Hungarian method (Kuhn 1955, Munkres 1957) in its shortest-augmenting-path form with
//! potentials, O(n^2 m) for n <= m rows.
//!
//! Waymo's matcher maximises the sum of integer weights (quantised IoUs, 0 where a pair may
//! not match) over a complete assignment; any maximum-weight assignment gives its counts,
//! up to ties between equal sums.

/// For each row of the `rows x cols` matrix `weight` (row-major, weights >= 0), the column
/// it is assigned to in an assignment of maximum total weight, or `None` when there are more
/// rows than columns and it has none.
pub fn max_weight(rows: usize, cols: usize, weight: &[i64]) -> Vec<Option<usize>> {
    debug_assert_eq!(weight.len(), rows * cols);
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    // Work with n <= m: transpose when there are more rows than columns.
    let transposed = rows > cols;
    let (n, m) = if transposed { (cols, rows) } else { (rows, cols) };
    let w =
        |i: usize, j: usize| if transposed { weight[j * cols + i] } else { weight[i * cols + j] };
    let max = weight.iter().copied().max().unwrap_or(0);
    // Minimise cost = max - w; 1-based arrays, index 0 the virtual start column.
    let cost = |i: usize, j: usize| max - w(i - 1, j - 1);
    let (mut u, mut v) = (vec![0i64; n + 1], vec![0i64; m + 1]);
    let mut row_of = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![i64::MAX; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let (mut delta, mut j1) = (i64::MAX, 0);
            for j in 1..=m {
                if !used[j] {
                    let reduced = cost(i0, j) - u[i0] - v[j];
                    if reduced < min_to[j] {
                        min_to[j] = reduced;
                        way[j] = j0;
                    }
                    if min_to[j] < delta {
                        delta = min_to[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; rows];
    for (j, &row) in row_of.iter().enumerate().skip(1) {
        if row != 0 {
            let (i, j) = (row - 1, j - 1);
            if transposed {
                out[j] = Some(i);
            } else {
                out[i] = Some(j);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The greedy choice (row 0 takes its best, 9) leaves row 1 with 1: total 10; the optimum
    /// crosses over, 8 + 7 = 15.
    #[test]
    fn beats_greedy() {
        assert_eq!(max_weight(2, 2, &[9, 8, 7, 1]), vec![Some(1), Some(0)]);
    }

    /// More rows than columns: the row left out is the one whose loss costs least. Rows
    /// 0..3 against 2 columns: [5, 0], [4, 3], [0, 1] -> 5 + 3 = 8, row 2 unassigned.
    #[test]
    fn rectangular() {
        assert_eq!(max_weight(3, 2, &[5, 0, 4, 3, 0, 1]), vec![Some(0), Some(1), None]);
        assert_eq!(max_weight(2, 3, &[5, 4, 0, 0, 3, 1]), vec![Some(0), Some(1)]);
        assert_eq!(max_weight(0, 3, &[]), Vec::<Option<usize>>::new());
    }

    /// Against every permutation of seeded 5 x 5 matrices.
    #[test]
    fn optimal_on_small_matrices() {
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 33) % 100) as i64
        };
        fn permutations(
            k: usize,
            used: &mut Vec<bool>,
            cur: &mut Vec<usize>,
            out: &mut Vec<Vec<usize>>,
        ) {
            if cur.len() == k {
                out.push(cur.clone());
                return;
            }
            for j in 0..k {
                if !used[j] {
                    used[j] = true;
                    cur.push(j);
                    permutations(k, used, cur, out);
                    cur.pop();
                    used[j] = false;
                }
            }
        }
        let mut all = Vec::new();
        permutations(5, &mut vec![false; 5], &mut Vec::new(), &mut all);
        for _ in 0..50 {
            let w: Vec<i64> = (0..25).map(|_| next()).collect();
            let best = all
                .iter()
                .map(|p| p.iter().enumerate().map(|(i, &j)| w[i * 5 + j]).sum::<i64>())
                .max()
                .unwrap();
            let got: i64 =
                max_weight(5, 5, &w).iter().enumerate().map(|(i, j)| w[i * 5 + j.unwrap()]).sum();
            assert_eq!(got, best);
        }
    }
}
