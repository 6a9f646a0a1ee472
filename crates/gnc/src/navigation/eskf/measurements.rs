//! The filter's measurement updates: a TRN fix, the altimeter's range, the pitot airspeed and
//! the air-flow pseudo-measurements (no sideslip, the trim angle of attack), each a gated
//! scalar update of [`NavFilter`] (docs/physics.md section 20).

use nalgebra::{Vector2, Vector3};
use titan_env::frame;

use super::{AB, BT, KA, NavFilter, P, TH, V, W, WZ};

impl NavFilter {
    #[inline(always)]
    pub(super) fn correct_fix(&mut self, t_img: f64, z: Vector2<f64>, terrain_m: f64) -> bool {
        // The estimate at the image time: now, less the filter's own motion since then.
        let back = self.disp.xy() - self.displacement_at(t_img);
        let predicted = self.p.xy() - back + self.bt;
        let range = frame::altitude_m(&self.p) - terrain_m;
        let sigma = self.sensors.nav_fix.sigma_m(range);
        let rn = sigma * sigma;
        // The two axes' noise is independent: gate on the pair's normalised innovation, then
        // update one axis after the other (the same result as the joint update).
        let r = z - predicted;
        let hn = [(P, 1.0), (BT, 1.0)];
        let he = [(P + 1, 1.0), (BT + 1, 1.0)];
        let pc = &self.cov;
        let snn = pc[(P, P)] + 2.0 * pc[(P, BT)] + pc[(BT, BT)] + rn;
        let see = pc[(P + 1, P + 1)] + 2.0 * pc[(P + 1, BT + 1)] + pc[(BT + 1, BT + 1)] + rn;
        let sne = pc[(P, P + 1)] + pc[(P, BT + 1)] + pc[(BT, P + 1)] + pc[(BT, BT + 1)];
        let det = snn * see - sne * sne;
        let nis = (r.x * r.x * see - 2.0 * r.x * r.y * sne + r.y * r.y * snn) / det;
        if det.is_nan() || det <= 0.0 || nis.is_nan() || nis > 2.0 * self.config.gate {
            return false;
        }
        self.correct_scalar(&hn, r.x, rn);
        let predicted = self.p.xy() - back + self.bt;
        self.correct_scalar(&he, z.y - predicted.y, rn);
        true
    }

    #[inline(always)]
    pub(super) fn correct_altimeter(&mut self, range_m: f64, terrain_m: f64) {
        let (alt, down) = frame::altitude_and_down_ned(&self.p);
        let agl = alt - terrain_m;
        let predicted = agl * (1.0 + self.ka);
        let k = 1.0 + self.ka;
        let h = [
            (P, -k * down.x),
            (P + 1, -k * down.y),
            (P + 2, -k * down.z),
            (KA, agl),
        ];
        // The noise is relative to the true range: scaled by the predicted one, since scaling
        // by the measured one would weight short readings more and bias the estimate low.
        let sigma = self.sensors.altimeter.sigma_m(predicted);
        self.correct(&h, range_m - predicted, sigma * sigma);
    }

    #[inline(always)]
    pub(super) fn correct_air(&mut self, airspeed_m_s: f64) {
        if !self.wind_initialized {
            // Start the wind where the pitot and the attitude put it: the air flows along
            // the trim direction at the measured airspeed.
            let a = self.q * self.trim_dir * airspeed_m_s;
            self.w = (self.v - a).xy();
            self.wind_initialized = true;
        }
        let a = self.v - self.air_wind();
        let speed = a.norm();
        if speed < 0.5 {
            return;
        }
        let p = &self.sensors.pitot;
        let sigma2 = p.sigma_m_s.powi(2)
            + p.bias_sigma_m_s.powi(2)
            + (p.scale_factor_sigma * speed).powi(2)
            + self.config.airspeed_extra_sigma_m_s.powi(2);
        let u = a / speed;
        let h = [
            (V, u.x),
            (V + 1, u.y),
            (V + 2, u.z),
            (W, -u.x),
            (W + 1, -u.y),
            (WZ, -u.z),
        ];
        self.correct(&h, airspeed_m_s - speed, sigma2);

        // No sideslip: the air's lateral component in body axes is zero.
        let (lateral, normal) = (self.lateral_dir, self.normal_dir);
        self.correct_air_flow(&lateral, false, self.config.sideslip_sigma_rad);
        // The trim angle of attack: the air's component normal to the trim direction in the
        // body's symmetry plane is the airspeed times the vehicle's own offset from the
        // nominal trim (a state: constant within a run), which ties the vertical velocity to
        // the pitch.
        self.correct_air_flow(&normal, true, self.config.angle_of_attack_sigma_rad);
    }

    /// The air-flow pseudo-measurement along the body axis `dir_body` (unit vector): the
    /// air-relative velocity's component there is zero, or, with `offset`, the airspeed times
    /// the angle-of-attack offset state; within `sigma_rad` of the airspeed.
    #[inline(always)]
    fn correct_air_flow(&mut self, dir_body: &Vector3<f64>, offset: bool, sigma_rad: f64) {
        let a = self.v - self.air_wind();
        let speed = a.norm();
        let e = self.q * dir_body;
        let value = e.dot(&a);
        // d(value)/d(dth) = (dth x e) . a / dth = e x a.
        let ht = e.cross(&a);
        let h = [
            (V, e.x),
            (V + 1, e.y),
            (V + 2, e.z),
            (TH, ht.x),
            (TH + 1, ht.y),
            (TH + 2, ht.z),
            (W, -e.x),
            (W + 1, -e.y),
            (WZ, -e.z),
            (AB, -speed),
        ];
        // Without the offset the last entry (the offset state's) is left out.
        let (r, len) = if offset {
            (speed * self.ab - value, h.len())
        } else {
            (-value, h.len() - 1)
        };
        let sigma = sigma_rad * speed;
        self.correct(&h[..len], r, sigma * sigma);
    }
}
