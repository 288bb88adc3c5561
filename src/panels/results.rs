//! Results: ω_lb, k_p, α, margins, stability checks, steady-state metrics, and the paper's table.

use resetlab_core::paper::{TableRow, TABLE_ROWS};
use resetlab_core::stability::Verdict;
use resetlab_core::units::rad_s_to_hz;

use super::{Panel, View};
use crate::action::Action;
use crate::state::Tab;
use crate::store::Needs;

pub struct ResultsPanel;

impl Panel for ResultsPanel {
    fn tab(&self) -> Tab {
        Tab::Results
    }

    fn needs(&self, _ctx: &egui::Context) -> Needs {
        Needs {
            freq: true,
            checks: true,
            time: true,
            ..Needs::default()
        }
    }

    fn title(&self) -> &'static str {
        "Results"
    }

    fn explain(&self) -> &'static str {
        "Margins from the first harmonic (DF) and from the base-linear loop; Lemma 1: sup rho(A_rho e^(A delta)) < 1; H_beta: Re[(beta Cp, 0, 1)(jwI - Acl)^-1 B0] > 0.\nk_p gives |L1(jw_c)| = 1; alpha gives the CgLp unit gain at w_c (docs/conventions.md).\nTry: lower gamma and watch the DF margin grow while the base-linear one stays."
    }

    fn show(&self, ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
        results_grid(ui, view);
        if let Some(c) = view.checks {
            ui.add_space(6.0);
            ui.label("θ_N(ω) on the analysis grid (sampled; a sufficient test: \"not proven\" is not \"unstable\")");
            super::theta::plot(ui, &c.theta, 180.0);
        }
        paper_table(ui, view, actions);
    }

    fn csv(&self, view: &View<'_>) -> String {
        super::time_csv(view)
    }
}

fn row(ui: &mut egui::Ui, name: &str, value: String) {
    ui.label(name);
    ui.label(value);
    ui.end_row();
}

fn results_grid(ui: &mut egui::Ui, view: &View<'_>) {
    let a = view.freq;
    egui::Grid::new("results").striped(true).show(ui, |ui| {
        let lbs = |v: &[f64]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.iter()
                    .map(|f| format!("{f:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        row(ui, "ω_lb (exact ψ)", format!("{} Hz", lbs(&a.w_lb_hz)));
        row(
            ui,
            "ω_lb (CRONE ψ)",
            format!("{} Hz", lbs(&a.w_lb_crone_hz)),
        );
        if let Some(e) = &a.build_error {
            ui.label("design");
            ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
            ui.end_row();
        }
        let Some(c) = view.checks else {
            time_rows(ui, view);
            return;
        };
        match &c.margins {
            Ok(m) => {
                row(ui, "k_p", format!("{:.4}", m.kp));
                if let Some(al) = m.alpha {
                    row(ui, "α", format!("{al:.4}"));
                }
                row(ui, "DF phase margin", format!("{:.2}°", m.phase_margin_deg));
                row(
                    ui,
                    "base-linear phase margin",
                    format!("{:.2}°", m.base_linear_phase_margin_deg),
                );
                row(ui, "crossover", format!("{:.2} Hz", m.crossover_hz));
            }
            Err(e) => {
                ui.label("margins");
                ui.colored_label(egui::Color32::RED, e);
                ui.end_row();
            }
        }
        if let Some(s) = c.base_linear_stable {
            let verdict = if s { "Hurwitz (stable)" } else { "UNSTABLE" };
            row(ui, "base-linear loop", verdict.into());
        }
        if let Some(l) = &c.lemma1 {
            let verdict = if l.holds { "holds" } else { "fails" };
            row(
                ui,
                "Lemma 1",
                format!(
                    "{verdict} (max ρ = {:.6}, ρ(A_ρ) = {:.3} as δ -> 0)",
                    l.max_spectral_radius, l.limit_delta_to_zero
                ),
            );
        }
        if let Some(h) = &c.h_beta {
            let detail = match (h.beta_interval, h.certificate_freq, &h.certificate) {
                (Some((lo, hi)), _, _) => format!("β in ({lo:.4e}, {hi:.4e})"),
                (None, Some(w), _) => format!("certificate at {:.2} Hz", rad_s_to_hz(w)),
                // Several resetting states: the β and P_ρ found (an LMI solved by search).
                (None, None, Some(c)) => {
                    let list = |v: &[f64]| {
                        let xs: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
                        format!("[{}]", xs.join(", "))
                    };
                    let rows: Vec<String> = c.p_rho.iter().map(|r| list(r)).collect();
                    format!(
                        "β = {}, P_ρ = [{}] (margin {:.2e}; {})",
                        list(&c.beta),
                        rows.join("; "),
                        c.margin,
                        h.note
                    )
                }
                _ => h.note.clone(),
            };
            let detail = match h.verdict {
                // Not checked: the note says why (e.g. two resetting states), no number.
                Verdict::NotChecked => h.note.clone(),
                _ => detail,
            };
            row(ui, "H_β", format!("{}: {detail}", h.verdict.label()));
        }
        if let Some(e) = &c.h_beta_error {
            row(ui, "H_β", format!("not checked: {e}"));
        }
        super::theta::row(ui, &c.theta);
        time_rows(ui, view);
    });
}

/// The closed-loop run's verdicts beside its numbers: stopped (why, and no metrics), periodic or
/// not, the two-reset orbit's roots, choice and validity.
fn time_rows(ui: &mut egui::Ui, view: &View<'_>) {
    if view.simulating {
        ui.label("time responses");
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("simulating; the rows below are the previous run");
        });
        ui.end_row();
    }
    let t = match view.time {
        Some(Ok(t)) => t,
        Some(Err(e)) => {
            ui.label("time responses");
            ui.colored_label(egui::Color32::RED, format!("Error: {e}"));
            ui.end_row();
            return;
        }
        None => return,
    };
    let c = &t.closed;
    let law = &c.law;
    if let Some(why) = &c.stopped {
        ui.label("closed-loop run");
        ui.colored_label(
            egui::Color32::RED,
            format!("stopped ({law}): {why}; no steady-state metrics"),
        );
        ui.end_row();
    }
    if let Some(p) = c.unstable_pole {
        row(
            ui,
            "base-linear loop pole",
            format!(
                "{:.4e} {:+.4e}j rad/s (right half plane: unstable)",
                p.re, p.im
            ),
        );
    }
    if let Some(ss) = &c.steady_state {
        let periodic = if ss.periodic {
            "periodic"
        } else {
            "NOT periodic: the state does not repeat, the numbers are of the last periods"
        };
        row(
            ui,
            "steady state",
            format!("{periodic} ({} periods used)", ss.periods_used),
        );
        row(
            ui,
            "resets per period",
            format!("{:.1} ({law})", ss.resets_per_period),
        );
        row(ui, "steady-state RMS of e", format!("{:.4e}", ss.rms));
        row(ui, "IAE per period", format!("{:.4e}", ss.iae_per_period));
        row(ui, "max |e|", format!("{:.4e}", ss.max_abs));
    }
    if let Some(tr) = &c.two_reset {
        let verdict = if tr.valid {
            "valid"
        } else {
            "INVALID: e crosses zero between the two resets"
        };
        let roots: Vec<String> = tr.roots_s.iter().map(|r| format!("{r:.4e}")).collect();
        row(
            ui,
            "two-reset orbit",
            format!(
                "{verdict}; {} root(s) of e(t₁) = 0 [{} s], chosen t₁ = {:.4e} s ({})",
                tr.roots,
                roots.join(", "),
                tr.chosen_t1_s,
                tr.rule
            ),
        );
    }
}

fn paper_table(ui: &mut egui::Ui, view: &View<'_>, actions: &mut Vec<Action>) {
    ui.separator();
    ui.horizontal(|ui| {
        ui.label("The paper's RMS/IAE tables, reproduced under the reset law of the side panel:");
        for set in [1u8, 2] {
            let r = ui.button(format!("Set {set}"));
            crate::platform::mark(&format!("table:Set {set}"), r.rect);
            if r.clicked() {
                actions.push(Action::RunTable(set));
            }
        }
        if let Some(Ok(rows)) = view.table {
            crate::platform::log_once(&format!("table-done:{}", rows.len()), || {
                format!("resetlab: table done: {} rows", rows.len())
            });
        }
        if view.table_running {
            ui.spinner();
            let done = view.table_progress.map_or(0, Vec::len);
            ui.label(format!("{done} of {TABLE_ROWS} rows"));
            if ui.button("Stop").clicked() {
                actions.push(Action::StopTable);
            }
        }
    });
    // While a table runs, its rows so far; else the last finished table.
    let shown = match (view.table_running, view.table_progress, view.table) {
        (true, Some(rows), _) => Some(Ok(rows)),
        (true, None, _) => None,
        (false, _, t) => t.map(|r| r.as_ref().map_err(String::as_str)),
    };
    match shown {
        Some(Ok(rows)) => {
            egui::ScrollArea::vertical()
                .id_salt("paper-table")
                .show(ui, |ui| table_grid(ui, rows));
            ui.label("IAE over 2, 2, 1.5, 0.5 s windows; the paper's PID RMS is ~1.15x below the exact linear value (docs/paper-reproduction.md).");
        }
        Some(Err(e)) => super::error(ui, e),
        None => {}
    }
}

fn table_grid(ui: &mut egui::Ui, rows: &[TableRow]) {
    egui::Grid::new("paper").striped(true).show(ui, |ui| {
        for h in [
            "controller",
            "f (Hz)",
            "RMS",
            "paper RMS",
            "IAE",
            "paper IAE",
            "resets/period",
            "law",
            "orbit valid",
        ] {
            ui.strong(h);
        }
        ui.end_row();
        for r in rows {
            ui.label(&r.controller);
            ui.label(format!("{}", r.freq_hz));
            ui.label(format!(
                "{:.3e} ({:+.0} %)",
                r.rms,
                100.0 * (r.rms / r.paper_rms - 1.0)
            ));
            ui.label(format!("{:.2e}", r.paper_rms));
            ui.label(format!(
                "{:.3e} ({:+.0} %)",
                r.iae,
                100.0 * (r.iae / r.paper_iae - 1.0)
            ));
            ui.label(format!("{:.2e}", r.paper_iae));
            ui.label(format!("{:.1}", r.resets_per_period));
            ui.label(&r.reset_law);
            ui.label(match r.valid {
                Some(true) => "yes",
                Some(false) => "no: extra crossings",
                None => "",
            });
            ui.end_row();
        }
    });
}
