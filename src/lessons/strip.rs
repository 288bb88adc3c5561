//! The strip above the panels: the presentation switches (zoom, theme, line width; applied by
//! `crate::presentation`), the lessons menu and the open lesson's card.

use resetlab_core::sim::SimResult;

use super::LessonAction;
use super::{card, menu, CheckCache};
use crate::action::Action;
use crate::presentation::presentation_bar;
use crate::state::AppState;

/// Draw the strip. `time` is the closed-loop run of the current state once it is fresh (the card's check reads it).
/// Presentation changes go straight into `state` (they are no edit of the design); what the
/// learner asked for (open or close a lesson) is returned.
pub fn strip(
    ui: &mut egui::Ui,
    state: &mut AppState,
    time: Option<&SimResult>,
    checks: &mut CheckCache,
    actions: &mut Vec<Action>,
) -> Option<LessonAction> {
    let mut asked = None;
    egui::Panel::top("teaching").show(ui, |ui| {
        ui.horizontal(|ui| {
            asked = menu(ui);
            ui.separator();
            if let Some(p) = presentation_bar(ui, &state.presentation) {
                state.presentation = p;
            }
        });
        if let Some(i) = state.lesson {
            let card = card(ui, state, i, time, checks, actions);
            asked = asked.or(card);
        }
    });
    asked
}
