//! The serde schema of a design, shared by the app (save/load, links) and the CLI (`--design`):
//! plain data in Hz, named `*_hz`, with `None` wherever docs/conventions.md has a rule (α, k_p, the CRONE
//! corner and order).

use serde::{Deserialize, Serialize};

use super::catalogue::FactorSpec;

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

impl ControllerSpec {
    /// The CgLp controller of Table tab:params (k_p by the crossover rule at 150 Hz).
    pub fn paper() -> Self {
        Self {
            kp: None,
            w_i_hz: 15.0,
            w_d_hz: 100.0,
            w_t_hz: 225.0,
            w_f_hz: 1500.0,
            w_c_hz: 150.0,
        }
    }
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

/// One block of the general loop: the product of its factors (none: the unit gain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Block {
    #[serde(default)]
    pub factors: Vec<FactorSpec>,
}

impl Block {
    /// The block of one factor.
    pub fn of(factor: FactorSpec) -> Self {
        Self {
            factors: vec![factor],
        }
    }
}

/// The general loop (docs/conventions.md, "The general loop"): e = r − y, v = C_pre e, the reset
/// element driven by v and reset when q = C_s v crosses zero, u = C_pos (u_R + C_par v), y = G u.
/// An absent C_pre, C_s or C_pos is 1, an absent C_par is 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_pre: Option<Block>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_s: Option<Block>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_par: Option<Block>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_pos: Option<Block>,
    pub plant: Block,
    /// `Some(f)`: C_pos is scaled so that |L₁(j2πf)| = 1 (the crossover rule of
    /// docs/conventions.md); `None`: the loop is taken as written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crossover_rule_hz: Option<f64>,
}

/// The schema version that carries a general loop.
pub const GENERAL_VERSION: u32 = 2;

/// A complete design: element, CgLp lead, controller and plant (version 1), or an element in a
/// general loop (version 2, `loop`; then `cglp`, `controller` and `plant` are not used and may be
/// absent). A version-1 file must carry its controller and plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DesignFile")]
pub struct Design {
    /// Absent in version-1 files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<u32>,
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
    /// The general loop (version 2); `None` is the paper's loop of the fields above.
    #[serde(default, rename = "loop", skip_serializing_if = "Option::is_none")]
    pub loop_: Option<LoopSpec>,
}

/// A design as a file holds it: controller and plant may be absent only in a general loop.
#[derive(Deserialize)]
struct DesignFile {
    #[serde(default)]
    version: Option<u32>,
    #[serde(default)]
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    element: Option<ElementSpec>,
    #[serde(default)]
    cglp: Option<CglpSpec>,
    #[serde(default)]
    controller: Option<ControllerSpec>,
    #[serde(default)]
    plant: Option<PlantSpec>,
    #[serde(default, rename = "loop")]
    loop_: Option<LoopSpec>,
}

impl TryFrom<DesignFile> for Design {
    type Error = String;

    fn try_from(f: DesignFile) -> std::result::Result<Self, String> {
        let general = f.loop_.is_some();
        if f.version.is_some_and(|v| v > GENERAL_VERSION) {
            return Err(format!(
                "design version {} is newer than this resetlab reads ({GENERAL_VERSION})",
                f.version.unwrap_or_default()
            ));
        }
        let required = |what: &str| {
            format!("missing field `{what}` (a version-1 design needs it; a version-2 design has a `loop`)")
        };
        let controller = match (f.controller, general) {
            (Some(c), _) => c,
            (None, true) => ControllerSpec::paper(),
            (None, false) => return Err(required("controller")),
        };
        let plant = match (f.plant, general) {
            (Some(p), _) => p,
            (None, true) => PlantSpec::stage(),
            (None, false) => return Err(required("plant")),
        };
        Ok(Design {
            version: f.version,
            name: f.name,
            description: f.description,
            element: f.element,
            cglp: f.cglp,
            controller,
            plant,
            loop_: f.loop_,
        })
    }
}
