//! Teaching mode: short lessons that follow the paper's storyline. Each sets a design and a view,
//! offers the one or two controls to move (drawn in the lesson card, highlighted), says what to look
//! for, and holds a live check computed by the core that turns green when the learner gets there.
//! Lessons open by link: `#lesson=N` (natively `RESETLAB_STATE='lesson=N'`), N counted from 1.

mod checks;
mod law;
mod list;
mod strip;

pub use checks::Verdict;
pub use law::law_slider;
pub use list::LESSONS;
pub use strip::strip;

use resetlab_core::sim::SimResult;

use crate::action::Action;
use crate::state::{AppState, SharedState, Tab};

/// A control a lesson asks the learner to move: a slider on one number of the shared state.
pub struct Knob {
    /// The slider's (accessible) label.
    pub label: &'static str,
    pub range: (f64, f64),
    pub log: bool,
    pub get: fn(&SharedState) -> Option<f64>,
    pub set: fn(&mut SharedState, f64),
    pub tip: &'static str,
}

/// One scene.
pub struct Lesson {
    pub title: &'static str,
    /// What to look for (a few sentences, real math glyphs).
    pub text: &'static str,
    /// The design and view it opens on.
    pub setup: fn(&mut SharedState),
    pub knobs: &'static [Knob],
    /// The live check; `time` is the closed-loop run of the current state, when the lesson needs
    /// one and it is up to date.
    pub check: fn(&SharedState, Option<&SimResult>) -> Verdict,
    /// Whether the check reads the closed-loop simulation.
    pub needs_time: bool,
}

/// What the lesson card asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LessonAction {
    Open(usize),
    Close,
}

/// The state a lesson opens on: the default view settings, then its own setup.
pub fn scene(index: usize) -> Option<SharedState> {
    let lesson = LESSONS.get(index)?;
    let mut shared = SharedState::default();
    (lesson.setup)(&mut shared);
    Some(shared)
}

/// Open lesson `index` in `state` (whether it exists).
pub fn open(state: &mut AppState, index: usize) -> bool {
    match scene(index) {
        Some(shared) => {
            state.shared = shared;
            state.lesson = Some(index);
            state.forget_plant_data();
            true
        }
        None => false,
    }
}

/// The lesson number of a `lesson=N` fragment (with or without '#'), as an index; an error for a
/// number that is no lesson; `None` for any other fragment.
pub fn from_fragment(fragment: &str) -> Option<Result<usize, String>> {
    let rest = fragment.trim_start_matches('#').strip_prefix("lesson=")?;
    Some(match rest.trim().parse::<usize>() {
        Ok(n) if (1..=LESSONS.len()).contains(&n) => Ok(n - 1),
        _ => Err(format!(
            "lesson '{rest}' does not exist (lessons 1 … {}); showing the default preset",
            LESSONS.len()
        )),
    })
}

/// What a verdict depends on: the lesson, the state, and the run (reset count, last sample).
type CheckKey = (usize, SharedState, Option<(usize, u64)>);

/// The check of the open lesson, recomputed only when the state it reads changed.
#[derive(Default)]
pub struct CheckCache {
    key: Option<CheckKey>,
    verdict: Option<Verdict>,
}

impl CheckCache {
    /// The verdict of lesson `index` on `shared` (and the run `time`, if it needs one).
    pub fn verdict(
        &mut self,
        index: usize,
        shared: &SharedState,
        time: Option<&SimResult>,
    ) -> Verdict {
        let Some(lesson) = LESSONS.get(index) else {
            return Verdict::waiting("no such lesson");
        };
        let time = if lesson.needs_time { time } else { None };
        // The run is told apart by its reset count and its last sample (cheap, exact enough).
        let tkey = time.map(|t| {
            (
                t.signals.resets_s.len(),
                t.signals.e.last().copied().unwrap_or(0.0).to_bits(),
            )
        });
        let key = (index, shared.clone(), tkey);
        if self.key.as_ref() != Some(&key) || self.verdict.is_none() {
            self.verdict = Some((lesson.check)(shared, time));
            self.key = Some(key);
        }
        self.verdict.clone().unwrap_or_else(|| Verdict::waiting(""))
    }
}

const HIGHLIGHT: egui::Color32 = egui::Color32::from_rgb(255, 190, 0);
const PASS: egui::Color32 = egui::Color32::from_rgb(40, 170, 60);

/// The lesson card (a strip above the view): title, text, the controls to move, the check,
/// previous/next. Edits go to `actions` like the side panel's.
pub fn card(
    ui: &mut egui::Ui,
    state: &AppState,
    index: usize,
    time: Option<&SimResult>,
    cache: &mut CheckCache,
    actions: &mut Vec<Action>,
) -> Option<LessonAction> {
    let lesson = LESSONS.get(index)?;
    crate::platform::log_once(&format!("lesson:{index}"), || {
        format!("resetlab: lesson {} drawn: {}", index + 1, lesson.title)
    });
    let mut asked = None;
    ui.horizontal(|ui| {
        if ui
            .add_enabled(index > 0, egui::Button::new("◀ Previous lesson"))
            .clicked()
        {
            asked = Some(LessonAction::Open(index - 1));
        }
        ui.heading(format!(
            "Lesson {} of {}: {}",
            index + 1,
            LESSONS.len(),
            lesson.title
        ));
        if ui
            .add_enabled(
                index + 1 < LESSONS.len(),
                egui::Button::new("Next lesson ▶"),
            )
            .clicked()
        {
            asked = Some(LessonAction::Open(index + 1));
        }
        if ui.button("Restart lesson").clicked() {
            asked = Some(LessonAction::Open(index));
        }
        if ui.button("Close lessons").clicked() {
            asked = Some(LessonAction::Close);
        }
    });
    ui.label(lesson.text);
    let shared = &state.shared;
    egui::Frame::group(ui.style())
        .stroke(egui::Stroke::new(2.0, HIGHLIGHT))
        .show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(HIGHLIGHT, "Move:");
                let mut edited = shared.clone();
                for knob in lesson.knobs {
                    let Some(mut v) = (knob.get)(shared) else {
                        continue;
                    };
                    let slider = egui::Slider::new(&mut v, knob.range.0..=knob.range.1)
                        .logarithmic(knob.log)
                        .text(knob.label);
                    if ui.add(slider).on_hover_text(knob.tip).changed() {
                        (knob.set)(&mut edited, v);
                    }
                }
                if edited.design != shared.design {
                    actions.push(Action::EditDesign(Box::new(edited.design.clone())));
                }
                if edited.sim != shared.sim {
                    actions.push(Action::EditSim(edited.sim.clone()));
                }
            });
        });
    let verdict = cache.verdict(index, shared, time);
    let (mark, color) = if verdict.passed {
        ("✔ Done:", PASS)
    } else {
        ("○ Goal:", ui.visuals().text_color())
    };
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(color, egui::RichText::new(mark).strong());
        ui.colored_label(color, &verdict.readout);
    });
    if shared.tab != tab_of(index) {
        ui.label(format!(
            "(this lesson is about the “{}” view)",
            crate::panels::panel(tab_of(index)).title()
        ));
    }
    asked
}

/// The view a lesson opens on.
pub fn tab_of(index: usize) -> Tab {
    scene(index).map(|s| s.tab).unwrap_or(Tab::Psi)
}

/// The lessons' menu (when none is open): one button per lesson.
pub fn menu(ui: &mut egui::Ui) -> Option<LessonAction> {
    let mut asked = None;
    ui.menu_button("Lessons", |ui| {
        for (i, l) in LESSONS.iter().enumerate() {
            if ui.button(format!("{}. {}", i + 1, l.title)).clicked() {
                asked = Some(LessonAction::Open(i));
                ui.close();
            }
        }
    });
    asked
}
