//! Synthetic residual tables: every standard variable filled with independent noise, the
//! residual a planted function of some of them plus Gaussian noise.

use hemiprint::effects::Variable;
use hemiprint::validation::{
    FlyoverInfo, Grain, MicrophoneInfo, ResidualSample, ResidualTable, VariableKind, share_values,
    standard_columns,
};

/// SplitMix64 with Box-Muller normals (deterministic test data).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Shape of a synthetic table.
pub struct Shape {
    pub flyovers: usize,
    pub mics: usize,
    pub frames: usize,
    pub bands: usize,
}

/// A table of `grain` samples; `residual(rng, flyover, mic, values)` gives the error (dB).
/// Continuous variables are independent uniform noise in [-10, 10]; microphone, ground
/// (mic % 2) and band (random) are set; outside-hull is random 0/1.
pub fn table(
    shape: &Shape,
    grain: Grain,
    seed: u64,
    mut residual: impl FnMut(&mut Rng, usize, usize, &[f64], &ResidualTable) -> f64,
) -> ResidualTable {
    let mut rng = Rng(seed);
    let mut columns = standard_columns();
    for c in &mut columns {
        match c.variable {
            Variable::Microphone => {
                c.labels = (0..shape.mics).map(|m| format!("M{m:02}")).collect()
            }
            Variable::GroundType => c.labels = vec!["grass".into(), "concrete".into()],
            Variable::Band => c.labels = (0..shape.bands).map(|b| format!("B{b}")).collect(),
            _ => {}
        }
    }
    let mut t = ResidualTable {
        flyovers: (0..shape.flyovers)
            .map(|f| FlyoverInfo {
                id: format!("F{f:03}"),
                description: if f % 2 == 0 {
                    "level flight"
                } else {
                    "descent 6 deg"
                }
                .into(),
                flight_type: if f % 2 == 0 { "level" } else { "descent" }.into(),
                t0_s: 0.0,
            })
            .collect(),
        microphones: (0..shape.mics)
            .map(|m| MicrophoneInfo {
                id: format!("M{m:02}"),
                ground: if m % 2 == 0 { "grass" } else { "concrete" }.into(),
                x_m: m as f64 * 10.0,
                y_m: 0.0,
            })
            .collect(),
        bands: (0..shape.bands).map(|b| format!("B{b}")).collect(),
        variables: columns.clone(),
        samples: Vec::new(),
        effects: Vec::new(),
    };
    for f in 0..shape.flyovers {
        for m in 0..shape.mics {
            for i in 0..shape.frames {
                let values: Vec<f64> = columns
                    .iter()
                    .map(|c| match (c.variable, c.kind) {
                        (Variable::Microphone, _) => m as f64,
                        (Variable::GroundType, _) => (m % 2) as f64,
                        (Variable::Band, _) => (rng.next_u64() % shape.bands as u64) as f64,
                        (_, VariableKind::Categorical) => (rng.next_u64() % 2) as f64,
                        (_, VariableKind::Continuous) => 20.0 * rng.uniform() - 10.0,
                    })
                    .collect();
                let e = residual(&mut rng, f, m, &values, &t);
                t.samples.push(ResidualSample::new(
                    grain,
                    f as u16,
                    m as u16,
                    i as f64 * 0.5,
                    70.0,
                    70.0 + e,
                    share_values(&values),
                ));
            }
        }
    }
    t
}

/// The value of `variable` in `values`.
pub fn value(t: &ResidualTable, values: &[f64], variable: Variable) -> f64 {
    values[t.column(variable).expect("standard column")]
}
