//! What the UI test files (ui, links_and_files, views) share: the app in a kittest harness.

use egui_kittest::Harness;
use resetlab::app::ResetLabApp;

/// The app in a 1280×900 harness, its first frames run (`Harness::run`).
pub fn harness(app: ResetLabApp) -> Harness<'static, ResetLabApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    h
}
