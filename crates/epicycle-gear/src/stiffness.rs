//! Time-varying mesh stiffness of a pair by the potential energy method (Sect. 2.1).
//!
//! For a contact at roll distance rho_1 on gear 1 (rho_2 on gear 2) one tooth pair has the
//! stiffness (Eq. 6)
//!
//!   k_pair = 1 / (1/k_h + 1/k_b1 + 1/k_s1 + 1/k_a1 + 1/k_f1 + 1/k_b2 + 1/k_s2 + 1/k_a2 + 1/k_f2),
//!
//! with the Hertz term k_h = pi E L / (4 (1 - nu^2)). The mesh stiffness at a position in the
//! mesh cycle is the sum over the pairs then in contact (Eq. 7): pairs follow each other
//! one base pitch apart along the path of contact, so the single- and double-pair zones
//! come from the geometry alone. Position tau in [0, 1) counts base pitches from the
//! instant a pair enters contact at the start of the path.

use crate::foundation;
use crate::geometry::{GearGeometry, Kind, MeshPair};
use crate::memo::Memo;
use crate::profile::{ToothBeam, ToothCompliance};
use serde::Serialize;

/// Which compliances enter the mesh stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessOptions {
    /// Fillet-foundation term on gear 1.
    pub foundation1: bool,
    /// Fillet-foundation term on gear 2.
    pub foundation2: bool,
}

/// The compliances of one tooth pair in contact at one point [m/N].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PairCompliance {
    /// Hertz contact.
    pub hertz: f64,
    /// Bending + shear + axial of gear 1.
    pub beam1: f64,
    /// Foundation of gear 1.
    pub foundation1: f64,
    /// Bending + shear + axial of gear 2.
    pub beam2: f64,
    /// Foundation of gear 2.
    pub foundation2: f64,
}

impl PairCompliance {
    /// Stiffness of the pair 1 / (sum of compliances) [N/m].
    pub fn stiffness(&self) -> f64 {
        1.0 / (self.hertz + self.beam1 + self.foundation1 + self.beam2 + self.foundation2)
    }
}

/// A pair's energy-method model.
#[derive(Debug, Clone)]
pub struct EnergyMethod {
    pub(crate) pair: MeshPair,
    pub(crate) tooth1: ToothBeam,
    pub(crate) tooth2: ToothBeam,
    /// The Hertz compliance over the whole face width [m/N].
    pub(crate) hertz: f64,
    youngs: f64,
    pub(crate) options: StiffnessOptions,
}

impl EnergyMethod {
    /// The pair (`g1` drives, see [`MeshPair`]) of material (E, nu).
    pub fn new(
        pair: &MeshPair,
        g1: &GearGeometry,
        g2: &GearGeometry,
        youngs: f64,
        poisson: f64,
        options: StiffnessOptions,
    ) -> Self {
        let l = pair.face_width;
        Self {
            pair: pair.clone(),
            tooth1: ToothBeam::new(g1, youngs, poisson, l),
            tooth2: ToothBeam::new(g2, youngs, poisson, l),
            hertz: 4.0 * (1.0 - poisson * poisson) / (std::f64::consts::PI * youngs * l),
            youngs,
            options,
        }
    }

    /// The fillet-foundation compliance of `tooth` under the load of `c` [m/N].
    pub(crate) fn foundation(&self, tooth: &ToothBeam, c: &ToothCompliance) -> f64 {
        let g = tooth.gear();
        foundation::compliance(
            c.load_angle,
            g.root_radius,
            tooth.root_half_angle(),
            g.body_radius,
            c.u_f,
            self.youngs,
            self.pair.face_width,
        )
    }

    /// Compliances of one pair in contact at roll distance `roll1` on gear 1.
    pub fn pair_compliance(&self, roll1: f64) -> PairCompliance {
        let r1 = self.tooth1.gear().radius_at_roll(roll1);
        let r2 = self.tooth2.gear().radius_at_roll(self.pair.roll2(roll1));
        let c1 = self.tooth1.compliance(r1);
        let c2 = self.tooth2.compliance(r2);
        let f1 = if self.options.foundation1 {
            self.foundation(&self.tooth1, &c1)
        } else {
            0.0
        };
        let f2 = if self.options.foundation2 {
            self.foundation(&self.tooth2, &c2)
        } else {
            0.0
        };
        PairCompliance {
            hertz: self.hertz,
            beam1: c1.total(),
            foundation1: f1,
            beam2: c2.total(),
            foundation2: f2,
        }
    }

    /// Mesh stiffness at position `tau` (base pitches from a pair's entry) [N/m], and the
    /// number of pairs in contact.
    pub fn mesh_stiffness(&self, tau: f64) -> (f64, usize) {
        let pb = self.pair.base_pitch;
        let tau = tau.rem_euclid(1.0);
        let mut k = 0.0;
        let mut pairs = 0;
        let mut s = tau * pb;
        // A tiny tolerance keeps the exact end of the path inside it.
        while s <= self.pair.path_length() * (1.0 + 1e-12) {
            k += self.pair_compliance(self.pair.roll_start + s).stiffness();
            pairs += 1;
            s += pb;
        }
        (k, pairs)
    }

    /// The pair.
    pub fn pair(&self) -> &MeshPair {
        &self.pair
    }
}

/// Mesh stiffness over one mesh cycle, sampled uniformly in tau.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStiffnessCurve {
    /// k(tau_i) at tau_i = i / n, i = 0 .. n-1 [N/m].
    pub samples: Vec<f64>,
    /// Number of pairs in contact at each sample.
    pub pairs: Vec<usize>,
    /// Contact ratio of the pair.
    pub contact_ratio: f64,
    /// Face width used [m].
    pub face_width: f64,
}

impl MeshStiffnessCurve {
    /// Evaluate the energy method at `n` points of the cycle.
    pub fn compute(method: &EnergyMethod, n: usize) -> Self {
        let (samples, pairs) = (0..n)
            .map(|i| method.mesh_stiffness(i as f64 / n as f64))
            .unzip();
        Self {
            samples,
            pairs,
            contact_ratio: method.pair().contact_ratio(),
            face_width: method.pair().face_width,
        }
    }

    /// Mean over the cycle [N/m].
    pub fn mean(&self) -> f64 {
        self.samples.iter().sum::<f64>() / self.samples.len() as f64
    }

    /// Minimum [N/m].
    pub fn min(&self) -> f64 {
        self.samples.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Maximum [N/m].
    pub fn max(&self) -> f64 {
        self.samples
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Largest stiffness while a single pair carries the load [N/m] (NaN if never single).
    pub fn single_pair_max(&self) -> f64 {
        self.samples
            .iter()
            .zip(&self.pairs)
            .filter(|(_, p)| **p == 1)
            .map(|(k, _)| *k)
            .fold(f64::NAN, f64::max)
    }

    /// Share of the cycle with two or more pairs in contact.
    pub fn multi_pair_share(&self) -> f64 {
        self.pairs.iter().filter(|p| **p >= 2).count() as f64 / self.pairs.len() as f64
    }
}

/// The default options of the paper: foundation on both external teeth of the
/// sun-planet pair; for the ring-planet pair on the planet and, optionally, on the ring.
pub fn options_for(kind2: Kind, internal_foundation: bool) -> StiffnessOptions {
    match kind2 {
        Kind::External => StiffnessOptions {
            foundation1: true,
            foundation2: true,
        },
        Kind::Internal => StiffnessOptions {
            foundation1: internal_foundation,
            foundation2: internal_foundation,
        },
    }
}

/// Energy-method curve and simulation model of one kind of mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairStiffness {
    /// The energy-method samples over one cycle (absent when a constant was given).
    pub curve: Option<MeshStiffnessCurve>,
    /// What the dynamic model evaluates.
    pub model: crate::MeshStiffnessModel,
}

/// The energy-method model of the sun-planet pair of `set`.
pub fn sun_planet_method(set: &crate::PlanetarySet) -> EnergyMethod {
    EnergyMethod::new(
        &set.sun_planet,
        &set.sun,
        &set.planet,
        set.youngs_modulus,
        set.poisson_ratio,
        options_for(Kind::External, false),
    )
}

/// The energy-method model of the ring-planet pair of `set`.
pub fn ring_planet_method(set: &crate::PlanetarySet, internal_foundation: bool) -> EnergyMethod {
    EnergyMethod::new(
        &set.ring_planet,
        &set.planet,
        &set.ring,
        set.youngs_modulus,
        set.poisson_ratio,
        options_for(Kind::Internal, internal_foundation),
    )
}

fn pair(
    method: EnergyMethod,
    constant: Option<f64>,
    mesh: &epicycle_params::Mesh,
) -> PairStiffness {
    match constant {
        Some(k) => PairStiffness {
            curve: None,
            model: crate::MeshStiffnessModel::constant(k),
        },
        None => {
            let curve = MeshStiffnessCurve::compute(&method, mesh.samples_per_cycle);
            let model = crate::MeshStiffnessModel::from_samples(
                &curve.samples,
                mesh.stiffness_model,
                mesh.harmonics,
            );
            PairStiffness {
                curve: Some(curve),
                model,
            }
        }
    }
}

/// The sun-planet and ring-planet stiffness of the last four gear sets computed in this
/// process (each some 0.6 MB with the Fourier model's tables), keyed by the gear set and
/// mesh parameters they were computed from.
///
/// The energy-method curves are most of a run's set-up (some 0.06 s for the paper's
/// gears): a load series, a sweep run through the library or `--jobs` computes them once.
static MEMO: Memo<(PairStiffness, PairStiffness)> = Memo::new(4);

/// Sun-planet and ring-planet stiffness as configured (energy method or given constants).
///
/// Computed once per gear set and mesh parameters in a process, then copied from a small
/// memo (the same values, bit for bit); [`clear_stiffness_memo`] empties it.
pub fn mesh_stiffness(
    set: &crate::PlanetarySet,
    mesh: &epicycle_params::Mesh,
) -> (PairStiffness, PairStiffness) {
    MEMO.get_or_compute(format!("{set:?}\n{mesh:?}"), || {
        compute_mesh_stiffness(set, mesh)
    })
}

/// Forget the stiffness computed so far (benchmarks of the cold set-up).
pub fn clear_stiffness_memo() {
    MEMO.clear();
}

/// [`mesh_stiffness`] without the memo.
pub fn compute_mesh_stiffness(
    set: &crate::PlanetarySet,
    mesh: &epicycle_params::Mesh,
) -> (PairStiffness, PairStiffness) {
    (
        pair(
            sun_planet_method(set),
            mesh.sun_planet_stiffness_n_per_m,
            mesh,
        ),
        pair(
            ring_planet_method(set, mesh.internal_foundation),
            mesh.ring_planet_stiffness_n_per_m,
            mesh,
        ),
    )
}

/// The sun-planet simulation model alone (benchmarks, quick looks).
pub fn sun_planet_model(
    set: &crate::PlanetarySet,
    mesh: &epicycle_params::Mesh,
) -> crate::MeshStiffnessModel {
    mesh_stiffness(set, mesh).0.model
}
