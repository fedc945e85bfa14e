//! Offline signal processing shared by the valve identification and the payload estimator.

/// Zero-phase moving average over `2 half + 1` samples (shorter at the ends).
pub fn moving_average(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let lo = k.saturating_sub(half);
            let hi = (k + half).min(x.len() - 1);
            x[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect()
}

/// Undoes a known first-order low-pass (time constant `tau_s`) on a signal sampled every
/// `period_s`: `x = x_hat + tau x_hat'`, the derivative by central differences (one-sided
/// at the ends, zero for a single sample).
pub fn undo_first_order_filter(x: &[f64], tau_s: f64, period_s: f64) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let lo = k.saturating_sub(1);
            let hi = (k + 1).min(x.len() - 1);
            let rate = if hi > lo {
                (x[hi] - x[lo]) / ((hi - lo) as f64 * period_s)
            } else {
                0.0
            };
            x[k] + tau_s * rate
        })
        .collect()
}
