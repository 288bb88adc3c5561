//! The reset laws' parameters as sliders (log scale), so that the regularisation of chattering
//! can be shown continuously: a dwell time τ, a sampling rate f_s. The parameter, its range and
//! its tooltip come from the core (`ResetLaw::param`).

use resetlab_core::sim::ResetLaw;

/// The slider of the law's parameter, if it has one; whether it moved.
pub fn law_slider(ui: &mut egui::Ui, law: &mut ResetLaw) -> bool {
    let Some((spec, v)) = law.param() else {
        return false;
    };
    match crate::sliders::param_slider(ui, spec, v) {
        Some(x) => {
            *law = law.with_param(x);
            true
        }
        None => false,
    }
}
