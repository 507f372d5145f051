//! The parameters the arm's FMUs share, declared once: the plant (`ModalArm`, `VsaArm`) and the
//! controller's model of it (`ModalLimitCycleController`) name, describe and bound them alike.

use crate::rigid::ArmParams;
use crate::spring::Spring;
use crate::vsa::VsaParams;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

fmu::group! {
    /// Geometry and masses of the links (Sec. V.A: 0.4 m, 5 kg).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Links {
        pub l1: f64 = 0.4 => parameter("l1", "Length of link 1").unit("m").min(0.0),
        pub l2: f64 = 0.4 => parameter("l2", "Length of link 2").unit("m").min(0.0),
        pub m1: f64 = 5.0 => parameter("m1", "Point mass at the middle of link 1").unit("kg").min(0.0),
        pub m2: f64 = 5.0 => parameter("m2", "Point mass at the middle of link 2").unit("kg").min(0.0),
    }
}

fmu::group! {
    /// Gravity of the arm's plane (vertical by default).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Gravity {
        pub g: f64 = 9.81 => parameter("g", "Gravitational acceleration along -y (0: horizontal plane)").unit("m/s2"),
    }
}

fmu::group! {
    /// Motor inertias and stiffening springs of the VSA joints: the matched stiffness preset
    /// `K_psi = (20, 10)` N m/rad, `B = 0.1` kg m^2.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct VsaDrive {
        pub b1: f64 = 0.1 => parameter("B1", "Motor inertia of joint 1").unit("kg.m2").min(0.0),
        pub b2: f64 = 0.1 => parameter("B2", "Motor inertia of joint 2").unit("kg.m2").min(0.0),
        pub k_psi1: f64 = 20.0 => parameter("K_psi1", "Stiffness preset of joint 1 (stiffness at zero deflection)").unit("N.m/rad").min(0.0),
        pub k_psi2: f64 = 10.0 => parameter("K_psi2", "Stiffness preset of joint 2 (stiffness at zero deflection)").unit("N.m/rad").min(0.0),
        pub phi0: f64 = 0.2 => parameter("phi0", "Deflection at which the spring stiffness has quadrupled").unit("rad").min(0.0),
    }
}

impl Links {
    /// The arm with these links in `gravity`.
    pub fn arm(&self, gravity: &Gravity) -> ArmParams {
        ArmParams {
            l1: self.l1,
            l2: self.l2,
            m1: self.m1,
            m2: self.m2,
            g: gravity.g,
        }
    }
}

impl VsaDrive {
    /// The VSA plant: `arm` driven through these motors and springs.
    pub fn plant(&self, arm: ArmParams) -> VsaParams {
        VsaParams {
            arm,
            b: Vector2::new(self.b1, self.b2),
            springs: [self.k_psi1, self.k_psi2].map(|k_psi| Spring {
                k_psi,
                phi0: self.phi0,
            }),
        }
    }
}
