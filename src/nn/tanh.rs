//! tanh, evaluated on the host by a branch-free formula the compiler vectorises, and entered
//! into the autodiff graph as two ops with its slope supplied.
//!
//! Why: burn-flex evaluates `tanh` element by element through libm's `tanhf` (8.8 ns per
//! element here) and `sigmoid` through `expf` (4.4 ns), and burn-autodiff's backward of either
//! evaluates it a second time; the four hidden activations were the costliest ops of a PPO
//! minibatch update (docs/benchmarks.md).
//!
//! tanh|x| = −m / (2 + m) with m = expm1(−2|x|) ∈ (−1, 0], which has no cancellation for small
//! |x|; expm1 is reduced to v = k·ln 2 + r, |r| ≤ ln 2 / 2, as expm1(v) = 2ᵏ·expm1(r) + (2ᵏ − 1),
//! with expm1(r) its Taylor polynomial to degree 8 (remainder below 1e-9 relative).

use burn::tensor::{Tensor, TensorData};

use crate::avx2::with_avx2;

/// Above this |x|, tanh(x) rounds to ±1 in f32 (tanh 9 = 1 − 3·10⁻⁸).
const SATURATION: f32 = 9.0;
/// ln 2 in two parts: k·LN2_HI is exact for the |k| ≤ 26 that occur.
const LN2_HI: f32 = 0.693_359_4;
const LN2_LO: f32 = -2.121_944_4e-4;
/// 1.5·2²³: adding it rounds an f32 of magnitude below 2²² to an integer, left in the low
/// mantissa bits.
const ROUNDER: f32 = 12_582_912.0;

/// tanh(x) in f32, within 3 ulp of the exact value (test below; libm's tanhf is within 1); NaN stays NaN.
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    let a = x.abs();
    // Written so that NaN fails the comparison and passes through.
    let a = if a > SATURATION { SATURATION } else { a };
    let v = -2.0 * a;
    let shifted = v * std::f32::consts::LOG2_E + ROUNDER;
    let k = shifted - ROUNDER;
    let k_int = shifted.to_bits() as i32 - ROUNDER.to_bits() as i32;
    let r = (v - k * LN2_HI) - k * LN2_LO;
    let poly = 1.0 / 2.0
        + r * (1.0 / 6.0
            + r * (1.0 / 24.0
                + r * (1.0 / 120.0
                    + r * (1.0 / 720.0 + r * (1.0 / 5040.0 + r * (1.0 / 40320.0))))));
    let expm1_r = r + r * r * poly;
    let two_k = f32::from_bits(((k_int + 127) << 23) as u32);
    let m = two_k * expm1_r + (two_k - 1.0);
    (-m / (2.0 + m)).copysign(x)
}

/// tanh(x), elementwise. Under autodiff the graph holds x·s + c, with the slope
/// s = 1 − tanh²(x) and c = tanh(x) − x·s computed on the host as constants: its gradient is
/// exactly the chain rule through tanh, and its value is tanh(x) to the rounding of one
/// addition (within 1 ulp).
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    let (shape, device) = (x.shape(), x.device());
    let host: Vec<f32> = x.clone().inner().into_data().try_into_vec().expect("f32 activations");
    let constant = |v: Vec<f32>| Tensor::<D>::from_data(TensorData::new(v, shape.clone()), &device);
    if !x.is_tracked() {
        return constant(with_avx2(
            #[inline(always)]
            || host.iter().map(|&x| tanh_f32(x)).collect(),
        ));
    }
    let (slope, offset) = with_avx2(
        #[inline(always)]
        || {
            // Three passes of plain maps rather than one loop of pushes: these vectorise.
            let y: Vec<f32> = host.iter().map(|&x| tanh_f32(x)).collect();
            let slope: Vec<f32> = y.iter().map(|&t| 1.0 - t * t).collect();
            // The same f32 product the backend's mul forms, so that x·s + c rounds back to y.
            let offset = y.iter().zip(&host).zip(&slope).map(|((&t, &x), &s)| t - x * s).collect();
            (slope, offset)
        },
    );
    x * constant(slope) + constant(offset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;

    /// Distance in units in the last place of `exact` (rounded to f32).
    fn ulps(got: f32, exact: f64) -> f64 {
        let e = exact as f32;
        let ulp = (f32::from_bits(e.abs().to_bits() + 1) - e.abs()) as f64;
        (got as f64 - exact).abs() / ulp
    }

    #[test]
    fn host_tanh_is_within_three_ulp_everywhere() {
        let mut worst = 0.0f64;
        let mut x = 1e-30f32;
        // Every 64th f32 from 1e-30 to 20, both signs.
        while x < 20.0 {
            for x in [x, -x] {
                let err = ulps(tanh_f32(x), (x as f64).tanh());
                assert!(err <= 3.0, "tanh({x}) = {}, exact {}", tanh_f32(x), (x as f64).tanh());
                worst = worst.max(err);
            }
            x = f32::from_bits(x.to_bits() + 64);
        }
        assert!(worst > 0.0, "the comparison ran");
        for (x, y) in [(0.0f32, 0.0f32), (-0.0, -0.0), (30.0, 1.0), (-1e30, -1.0)] {
            assert_eq!(tanh_f32(x).to_bits(), y.to_bits(), "tanh({x})");
        }
        assert_eq!(tanh_f32(f32::INFINITY), 1.0);
        assert!(tanh_f32(f32::NAN).is_nan());
    }

    /// The loop compiled for AVX2 (where this CPU has it) gives the baseline build's bits.
    #[test]
    fn avx2_and_baseline_tanh_agree_bit_for_bit() {
        let xs: Vec<f32> = (0..100_003).map(|k| (k as f32 - 50_000.0) * 2.3e-4).collect();
        let base: Vec<u32> = xs.iter().map(|&x| tanh_f32(x).to_bits()).collect();
        let wide: Vec<u32> = with_avx2(
            #[inline(always)]
            || xs.iter().map(|&x| tanh_f32(x).to_bits()).collect(),
        );
        assert!(base == wide);
    }

    #[test]
    fn tensor_tanh_has_tanh_values_and_gradient() {
        let device = Device::flex().autodiff();
        let xs: Vec<f32> =
            (-2000..=2000).map(|k| k as f32 * 0.005).chain([1e-6, -30.0, 30.0]).collect();
        let n = xs.len();
        let x = Tensor::<1>::from_data(TensorData::new(xs.clone(), [n]), &device).require_grad();
        let y = tanh(x.clone());
        // A loss that weights elements differently, so the chain rule is exercised.
        let w: Vec<f32> = (0..n).map(|k| 1.0 + (k % 7) as f32).collect();
        let w_t = Tensor::<1>::from_data(TensorData::new(w.clone(), [n]), &device);
        let grads = (y.clone() * w_t).sum().backward();
        let dy: Vec<f32> = x.grad(&grads).unwrap().into_data().try_into_vec().unwrap();
        let y: Vec<f32> = y.into_data().try_into_vec().unwrap();
        let untracked: Vec<f32> =
            tanh(Tensor::<1>::from_data(TensorData::new(xs.clone(), [n]), &device))
                .into_data()
                .try_into_vec()
                .unwrap();
        for (k, &x) in xs.iter().enumerate() {
            let exact = (x as f64).tanh();
            assert!(ulps(y[k], exact) <= 4.0, "tanh({x}) = {}, exact {exact}", y[k]);
            assert_eq!(untracked[k], tanh_f32(x), "untracked tanh({x})");
            let slope = w[k] as f64 * (1.0 - exact * exact);
            assert!((dy[k] as f64 - slope).abs() <= 1e-6 * w[k] as f64, "tanh'({x}) = {}", dy[k]);
        }
    }
}
