//! Parameter initialisation drawn from the run's own RNG (not burn's global one), so that a
//! seed fixes the initial network.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// How linear layers are initialised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// Orthogonal weights with a per-layer gain, zero biases (Saxe et al. 2013; the gains
    /// √2 / 0.01 / 1.0 follow OpenAI Baselines and CleanRL).
    Orthogonal,
    /// Weights and biases from U(−1/√fan_in, 1/√fan_in): burn's and PyTorch's default for
    /// linear layers.
    Default,
}

/// A `rows × cols` matrix (row-major) with orthonormal rows or columns, scaled by `gain`:
/// the QR of a Gaussian matrix with the signs fixed by diag(R), as PyTorch's
/// `nn.init.orthogonal_` (done here by modified Gram–Schmidt, which yields the same Q).
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut impl Rng) -> Vec<f64> {
    // Orthonormalise the columns of the taller orientation.
    let (tall, short) = (rows.max(cols), rows.min(cols));
    let mut q: Vec<Vec<f64>> = (0..short)
        .map(|_| (0..tall).map(|_| rng.sample::<f64, _>(StandardNormal)).collect())
        .collect();
    for j in 0..short {
        let (done, rest) = q.split_at_mut(j);
        let v = &mut rest[0];
        for u in done.iter() {
            let dot: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(a, b)| *a -= dot * b);
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
    }
    // q[j] is column j of a tall × short matrix; lay it out as rows × cols.
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            out[r * cols + c] = gain * if rows >= cols { q[c][r] } else { q[r][c] };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn orthogonal_is_orthonormal_times_gain() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for (rows, cols) in [(5, 3), (3, 5), (4, 4)] {
            let m = orthogonal(rows, cols, 2.0, &mut rng);
            // The smaller Gram matrix is gain² · I.
            let (n, along_rows) = if rows <= cols { (rows, true) } else { (cols, false) };
            for a in 0..n {
                for b in 0..n {
                    let dot: f64 = if along_rows {
                        (0..cols).map(|c| m[a * cols + c] * m[b * cols + c]).sum()
                    } else {
                        (0..rows).map(|r| m[r * cols + a] * m[r * cols + b]).sum()
                    };
                    let want = if a == b { 4.0 } else { 0.0 };
                    assert!((dot - want).abs() < 1e-9, "{rows}x{cols} gram[{a},{b}] = {dot}");
                }
            }
        }
    }
}
