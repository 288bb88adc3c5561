//! The serde schema of a design, shared by the app (save/load, links) and the CLI (`--design`):
//! plain data in Hz, named `*_hz`, with `None` wherever docs/conventions.md has a rule (α, k_p, the CRONE
//! corner and order).

use serde::{Deserialize, Serialize};

/// The reset element of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ElementSpec {
    Clegg,
    Gci {
        gamma: f64,
    },
    /// Proportional-Clegg integrator: 1 + ω_ri/s, the integrator reset by γ.
    Pci {
        w_ri_hz: f64,
        gamma: f64,
    },
    Fore {
        w_ra_hz: f64,
        gamma: f64,
    },
    Sore {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
    },
    Sosre {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
    },
    Fosre {
        w_ra_hz: f64,
        beta: f64,
        gamma: f64,
        lambda: f64,
        w_l_hz: f64,
        /// CRONE upper corner; default 10⁴ ω_l.
        #[serde(default)]
        w_h_hz: Option<f64>,
        /// CRONE pairs; default ⌈log₁₀(ω_h/ω_l)⌉ + 1.
        #[serde(default)]
        crone_n: Option<usize>,
    },
    /// A user element (A, B, C, D, A_ρ); A and A_ρ as rows.
    General {
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
        d: f64,
        a_rho: Vec<Vec<f64>>,
    },
}

impl ElementSpec {
    /// Lower-case kind name as in the JSON.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ElementSpec::Clegg => "clegg",
            ElementSpec::Gci { .. } => "gci",
            ElementSpec::Pci { .. } => "pci",
            ElementSpec::Fore { .. } => "fore",
            ElementSpec::Sore { .. } => "sore",
            ElementSpec::Sosre { .. } => "sosre",
            ElementSpec::Fosre { .. } => "fosre",
            ElementSpec::General { .. } => "general",
        }
    }
}

/// The CgLp's linear lead D(s) (its low-pass corner is the controller's ω_f).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CglpSpec {
    /// ω_r = α ω_rα; `None` applies the α rule (unit CgLp first-harmonic gain at ω_c).
    #[serde(default)]
    pub alpha: Option<f64>,
}

/// PI, tamed derivative, low-pass and the crossover target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSpec {
    /// `None` applies the crossover rule |L₁(jω_c)| = 1.
    #[serde(default)]
    pub kp: Option<f64>,
    pub w_i_hz: f64,
    pub w_d_hz: f64,
    pub w_t_hz: f64,
    pub w_f_hz: f64,
    pub w_c_hz: f64,
}

/// Plant num(s)/den(s), descending powers of s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantSpec {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl PlantSpec {
    /// The paper's precision stage, eq:plant: 3.038e4/(s² + 0.7413 s + 243.3).
    pub fn stage() -> Self {
        Self {
            num: vec![3.038e4],
            den: vec![1.0, 0.7413, 243.3],
        }
    }
}

/// A complete design: element, CgLp lead, controller and plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// `None`: a linear controller (PID).
    #[serde(default)]
    pub element: Option<ElementSpec>,
    /// `None`: no lead after the element.
    #[serde(default)]
    pub cglp: Option<CglpSpec>,
    pub controller: ControllerSpec,
    pub plant: PlantSpec,
}
