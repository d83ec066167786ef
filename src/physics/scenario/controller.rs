//! `[controller]` and its gain tables (`[controller.taut]`,
//! `[controller.flexible]`, `[controller.open_loop]`, `[controller.attitude]`),
//! validated into a [`ControllerConfig`].

use super::*;

/// `[controller]` and its gain tables.
pub(super) fn controller(
    c: &ControllerSection,
    model: &Model,
    limits: Limits,
) -> Result<ControllerConfig, ScenarioError> {
    let kind = match c.model.as_str() {
        "full" => ModelKind::Full,
        "simplified" => ModelKind::Simplified,
        other => {
            return err(
                "[controller] model",
                format!("must be \"full\" or \"simplified\", got \"{other}\""),
            );
        }
    };
    let a = c.attitude.clone().unwrap_or_default();
    let attitude = AttitudeGains {
        k_r: positive("[controller.attitude] kR", a.k_r)?,
        k_omega: positive("[controller.attitude] kOmega", a.k_omega)?,
        eps: positive("[controller.attitude] eps", a.eps)?,
        b1d: unit3("[controller.attitude] b1d", &a.b1d)?,
    };
    let mode = match c.mode.as_str() {
        "taut" => taut_mode(c.taut.clone().unwrap_or_default())?,
        "flexible" => flexible_mode(c.flexible.clone().unwrap_or_default(), model)?,
        "open-loop" => open_loop_mode(c.open_loop.clone().unwrap_or_default(), model)?,
        "none" => Mode::None,
        other => {
            return err(
                "[controller] mode",
                format!(
                    "must be one of \"taut\", \"flexible\", \"open-loop\", \"none\", got \"{other}\""
                ),
            );
        }
    };
    Ok(ControllerConfig {
        mode,
        model: kind,
        attitude,
        limits,
    })
}

/// `[controller.taut]`: gains, T_d and the desired direction.
fn taut_mode(s: TautSection) -> Result<Mode, ScenarioError> {
    let trajectory = match (&s.trajectory, &s.direction) {
        (Some(_), Some(_)) => {
            return err(
                "[controller.taut] direction",
                "give either trajectory or direction, not both",
            );
        }
        (Some(name), None) if name == "figure-eight" => DirectionTrajectory::FigureEight,
        (Some(name), None) => {
            return err(
                "[controller.taut] trajectory",
                format!("must be \"figure-eight\", got \"{name}\""),
            );
        }
        (None, Some(d)) => DirectionTrajectory::Fixed(unit3("[controller.taut] direction", d)?),
        (None, None) => DirectionTrajectory::FigureEight,
    };
    Ok(Mode::Taut(TautGains {
        kq: positive("[controller.taut] kq", s.kq)?,
        kw: positive("[controller.taut] kw", s.kw)?,
        tension: positive("[controller.taut] tension", s.tension)?,
        trajectory,
    }))
}

/// `[controller.flexible]` (n ≥ 2: (eqn xddotFT) needs it).
fn flexible_mode(s: FlexibleSection, model: &Model) -> Result<Mode, ScenarioError> {
    let n = model.n();
    if n < 2 {
        return err(
            "[controller] mode",
            "\"flexible\" needs [tether] links ≥ 2 (for n = 1, 𝓑(q) of (eqn xddotFT) is singular)",
        );
    }
    if let Err(e) = crate::physics::controller::flexible::check_links(n) {
        return err("[controller] mode", format!("\"flexible\": {e}"));
    }
    let delta = s.delta;
    if !(delta.is_finite() && delta > 0.0 && delta < 1.0) {
        return err(
            "[controller.flexible] delta",
            format!("must be in (0, 1), got {delta}"),
        );
    }
    if !(s.switch_time.is_finite() && s.switch_time >= 0.0) {
        return err(
            "[controller.flexible] switch_time",
            format!("must be ≥ 0, got {}", s.switch_time),
        );
    }
    let (kx, kv) = (
        positive("[controller.flexible] kx", s.kx)?,
        positive("[controller.flexible] kv", s.kv)?,
    );
    // ë + k_v ė + k_x e + k_I ∫e = 0 is stable iff k_I < k_x k_v (Routh–Hurwitz).
    let k_i = s.integral;
    if !(k_i.is_finite() && k_i >= 0.0 && k_i < kx * kv) {
        return err(
            "[controller.flexible] integral",
            format!(
                "must be ≥ 0 and below kx·kv = {} (beyond it the tracking error's s³ + kv s² + kx s + k_I is unstable), got {k_i}",
                kx * kv
            ),
        );
    }
    let lqr_r = positive("[controller.flexible] lqr_r", s.lqr_r)?;
    let key = "[controller.flexible] lqr_integral";
    let lqr_integral = match s.lqr_integral {
        None => None,
        Some(_) if k_i == 0.0 => {
            return err(
                key,
                "weighs the integral action's state, which runs only with integral > 0 (set integral, or drop lqr_integral)",
            );
        }
        Some(w) => {
            let w = positive(key, w)?;
            // The LQI's integral gain is k_s = √(q_I / r) exactly (the return
            // difference at ω → 0; checked against the solve in
            // linearization.rs), so its horizontal gain k_s / m_T is known
            // here, and it drives the tracking phase's error too.
            let k_h = (w / lqr_r).sqrt() / model.total_mass();
            if k_h >= kx * kv {
                return err(
                    key,
                    format!(
                        "gives the horizontal integral gain √(lqr_integral / lqr_r) / m_T = {k_h:.4} 1/s³, not below kx·kv = {} (the tracking error's s³ + kv s² + kx s + k would be unstable), got {w}",
                        kx * kv
                    ),
                );
            }
            Some(w)
        }
    };
    Ok(Mode::Flexible(FlexibleGains {
        kx,
        kv,
        delta,
        gamma: positive("[controller.flexible] gamma", s.gamma)?,
        switch_time: s.switch_time,
        lqr_q: positive("[controller.flexible] lqr_q", s.lqr_q)?,
        lqr_r,
        integral: k_i,
        lqr_integral,
    }))
}

/// `[controller.open_loop]`: defaults hold the whole weight up.
fn open_loop_mode(s: OpenLoopSection, model: &Model) -> Result<Mode, ScenarioError> {
    let w = model.total_mass() * model.g;
    let thrust = s
        .thrust
        .map(|v| finite3("[controller.open_loop] thrust", &v))
        .transpose()?;
    let f = match s.f {
        Some(f) if !f.is_finite() => {
            return err(
                "[controller.open_loop] f",
                format!("must be finite, got {f}"),
            );
        }
        Some(f) => f,
        None => w,
    };
    let moment = s
        .moment
        .map(|v| finite3("[controller.open_loop] moment", &v))
        .transpose()?;
    Ok(Mode::OpenLoop(OpenLoop {
        thrust: thrust.unwrap_or(V3::new(0.0, 0.0, -w)),
        f,
        moment: moment.unwrap_or_else(V3::zeros),
    }))
}

/// RK4's stability bound on the attitude poles (SPEC §1): a warning, not an
/// error, when `dt` times the fastest pole is past it.
pub(super) fn attitude_warning(
    c: &ControllerConfig,
    inertia: &[f64; 3],
    dt: f64,
) -> Option<String> {
    if c.model != ModelKind::Full || !matches!(c.mode, Mode::Taut(_) | Mode::Flexible(_)) {
        return None;
    }
    let jmin = inertia.iter().cloned().fold(f64::INFINITY, f64::min);
    let fastest = c.attitude.fastest_pole(jmin);
    (fastest * dt > 2.78).then(|| {
        format!(
            "[controller.attitude]: the fastest attitude pole ({fastest:.0} s⁻¹) times dt exceeds RK4's stability bound 2.78: the run will diverge"
        )
    })
}
