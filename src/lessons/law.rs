//! The reset laws' parameters as sliders (log scale), so that the regularisation of chattering
//! can be shown continuously: a dwell time τ, a sampling rate f_s.

use resetlab_core::sim::ResetLaw;

/// τ: from far below the loop's ringing period to a tenth of a 0.2 Hz period (s).
pub const DWELL_S: std::ops::RangeInclusive<f64> = 1e-5..=0.5;
/// f_s: from a slow digital controller to far above the loop's bandwidth (Hz).
pub const SAMPLING_HZ: std::ops::RangeInclusive<f64> = 50.0..=1e6;

/// The slider of the law's parameter, if it has one; whether it moved.
pub fn law_slider(ui: &mut egui::Ui, law: &mut ResetLaw) -> bool {
    match law {
        ResetLaw::Dwell { tau_s } => ui
            .add(
                egui::Slider::new(tau_s, DWELL_S)
                    .logarithmic(true)
                    .text("dwell time τ (s)"),
            )
            .on_hover_text("Zero crossings of e within τ of the last reset are ignored")
            .changed(),
        ResetLaw::Sampled { f_s_hz } => ui
            .add(
                egui::Slider::new(f_s_hz, SAMPLING_HZ)
                    .logarithmic(true)
                    .text("sampling rate f_s (Hz)"),
            )
            .on_hover_text("A digital controller: reset when sign e[k] ≠ sign e[k−1], at rate f_s")
            .changed(),
        ResetLaw::Exact | ResetLaw::TwoReset => false,
    }
}
