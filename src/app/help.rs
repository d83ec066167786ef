//! What the window tells a user who asks: a tooltip for every control of
//! the panel (what it is, its unit, the paper's equation it enters), and
//! the keys and mouse gestures of the help overlay (h or F1).

/// The keyboard shortcuts, as the help overlay lists them. Active while no
/// text field has the keyboard.
pub const SHORTCUTS: [(&str, &str); 5] = [
    ("space", "pause / resume"),
    ("s", "one step (while paused)"),
    ("r", "reset: restart from the scenario as edited"),
    ("h or F1", "this help"),
    ("Esc", "close this help"),
];

/// The 3D view's mouse gestures.
pub const GESTURES: [(&str, &str); 5] = [
    ("drag", "orbit the camera"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    (
        "Ctrl + drag on the tether",
        "pull that point with a spring (let go: release)",
    ),
    (
        "Shift + click",
        "add a waypoint to the reference, 4 s after the last (SPEC §9)",
    ),
];

/// The tooltip of the control labelled `label`, if it has one (every
/// control of the panel has: a test walks them all).
pub fn tip(label: &str) -> Option<&'static str> {
    Some(match label {
        "?" => "The keys and mouse gestures (key: h or F1).",
        // Run.
        "pause" | "resume" => "Stops or restarts the physics clock (key: space).",
        "step" => "One fixed RK4 step of dt while paused (key: s).",
        "reset" => "Restarts from the scenario as edited in this panel (key: r).",
        "real-time factor" => {
            "Simulated seconds per wall-clock second (0.1–10). The physics steps at its fixed dt whatever the frame rate."
        }
        "as fast as possible" => {
            "Steps as fast as the CPU allows (the status shows the rate reached)."
        }
        // Timeline.
        "timeline, s" => "While paused: shows a recorded instant (every 10 ms of simulated time).",
        "replay" | "stop replay" => "Plays the recorded instants on at the real-time factor.",
        "live" => "Back from the recorded instants to the running one.",
        "resume here" => {
            "Goes on from the instant shown, with the controller that ran then: a new branch (later records are dropped)."
        }
        "pin: gain changes run as a ghost" => {
            "While pinned, a gain change starts a second (ghost) run from t = 0 with the new gains beside the live one, which keeps its gains."
        }
        // Record.
        "record view" | "stop recording" => {
            "Records the 3D view to a video or GIF in the output folder."
        }
        "mp4" | "gif" => "The format of the next recording (mp4 needs ffmpeg).",
        "save run as CSV" => {
            "Writes the recorded instants as the CSV of `tetherquad simulate` (every 10 ms)."
        }
        // Scenario.
        "shipped" => {
            "The scenarios shipped with tetherquad: the paper's Figs. 2–5 and four in wind or on a moving ground station."
        }
        "open" => "Loads the scenario file (TOML) at the path typed beside it.",
        "save scenario" => "Writes the scenario as edited, with the controller that runs, as TOML.",
        // Controller.
        "taut" => {
            "Section III: tracks a tether direction q_d and a tension T_d (eqns (u_par), (u_perp))."
        }
        "flexible" => {
            "Section IV: output-feedback linearization (eqn uFT) until switch_time, then the LQR stabilizer (eqn uLC). At most 200 links."
        }
        "open-loop" => "Constant thrust and moment (no feedback).",
        "none" => "No input: the chain and the vehicle fall freely.",
        "full" => {
            "The full model: thrust u = −f R e3 through the attitude dynamics (eqns dotR, Wdot)."
        }
        "simplified" => "The simplified model: the thrust vector u acts directly (no attitude).",
        "kq" => {
            "Direction gain k_q of (eqn u_perp), 1/s²: stiffness of the tether direction error e_q."
        }
        "kw" => "Rate gain k_ω of (eqn u_perp), 1/s: damping of the direction rate error e_ω.",
        "T_d, N" => {
            "Desired tension T_d at the vehicle, N (eqn u_par): the taut law holds it exactly in the simplified model."
        }
        "kx" => "Position gain k_x of (eqn uFT), 1/s².",
        "kv" => "Velocity gain k_v of (eqn uFT), 1/s.",
        "delta" => {
            "δ of Section IV: the tracking goal is (1 − δ) x_d, short of the taut end (0 < δ < 1)."
        }
        "gamma" => {
            "γ of Section IV, 1/s: how fast the desired path y_d(t) moves from the start to (1 − δ) x_d."
        }
        "switch_time, s" => {
            "When the LQR stabilizer (eqn uLC) takes over from the linearizing law (eqn uFT), s."
        }
        "lqr_q" => "LQR state weight: Q = lqr_q I on the 4n linear states of (eqn LEOM).",
        "lqr_r" => "LQR input weight: R = lqr_r I on the thrust perturbation δu (eqn uLC).",
        "clear the reference" => {
            "Drops the own reference (waypoints or a CSV): the mode's own path again."
        }
        "integral k_I, 1/s³ (beyond the paper)" => {
            "Integral action on e_x in both phases, which the paper's Section IV does not have: −k_I ∫e_x dt joins the commanded acceleration, so a steady wind no longer holds the vehicle off x_d. 0 is the paper's law; it must stay below kx·kv."
        }
        "LQI weight of ∫e_x (lqr_integral)" => {
            "Beyond the paper: the stabilizer's Riccati equation solved with ∫e_x as a state (an LQI), so the integral and the chain's modes are damped together. Its horizontal integral gain √(lqr_integral / lqr_r) / m_T also drives the tracking phase. Off: the weight lqr_r (k_I m_T)², whose gain is k_I."
        }
        "lqr_integral" => {
            "The LQI's weight of ∫e_x's horizontal components (beside Q = lqr_q I): larger holds the vehicle nearer x_d in gusts (wind-integral-n5: 30). Its gain √(lqr_integral / lqr_r) / m_T must stay below kx·kv."
        }
        "kR" => "Attitude gain k_R of (eqn Mi), N m: stiffness of the attitude error e_R.",
        "kOmega" => "Rate gain k_Ω of (eqn Mi), N m s: damping of the body-rate error e_Ω.",
        "eps" => {
            "ε of the attitude loop: the time-scale separation of the commanded attitude (smaller: faster attitude)."
        }
        "f, N (full)" => "Open loop, full model: the constant thrust magnitude f, N.",
        "upward u, N (simplified)" => {
            "Open loop, simplified model: the constant upward thrust −u·e3, N."
        }
        "reset gains" => "Back to the gains of the scenario file as loaded.",
        // Tether.
        "links n" => {
            "Number of rigid links of the tether (restarts the run; flexible: at most 200)."
        }
        "tether mass, kg" => "Total mass of the tether, spread evenly over its links, kg.",
        "tether length, m" => "Total length of the tether, spread evenly over its links, m.",
        "set the step by hand (expert)" => {
            "Overrides the window's step (the scenario's, or shorter where short links need it)."
        }
        "step dt, ms" => {
            "The integration step by hand, ms. Too long a step diverges; the message then names a stable one."
        }
        // Disturbance.
        "impulse (2 N·s along e1)" => "A 2 N·s push on the vehicle along e1, spread over 10 ms.",
        "gust" => "The force above on the vehicle for the duration given, N.",
        "duration, s" => "How long the gust force acts, s.",
        // Environment.
        "wind speed, m/s" => "Mean wind speed at the reference height, m/s (SPEC §6).",
        "wind blows toward, °" => {
            "The direction the wind blows towards, from e1 (0°) to e2 (90°); the rose beside shows it."
        }
        "shear exponent α" => {
            "Power-law shear: speed ∝ (height / reference height)^α (0: uniform)."
        }
        "Dryden gusts" => "Turbulence: a seeded Dryden gust field on top of the mean wind.",
        "gust σ, m/s" => "Standard deviation of the gusts, m/s.",
        "tether diameter, mm (0: no drag)" => {
            "Tether diameter for its aerodynamic drag, mm (0: the tether feels no wind)."
        }
        "vehicle C_d A, m²" => {
            "The vehicle's drag coefficient times its area, m² (0: no drag on the vehicle)."
        }
        "measured states (beyond the paper)" => {
            "The controller sees measurements (SPEC §9): seeded noise on the links, the attitude and the gyro, a rate and a latency. The plant stays exact; the CSV adds meas_err_x and meas_err_R."
        }
        "link noise σ, rad" => "σ of each link direction's rotation error per axis (exp(n^) q_i).",
        "link rate noise σ, rad/s" => "σ of each link rate's error per axis (kept normal to q_i).",
        "attitude noise σ, rad" => "σ of the attitude's rotation error per axis (R exp(n^)).",
        "gyro noise σ, rad/s" => "σ of the body-rate error per axis.",
        "controller rate" => {
            "How often the controller runs; between updates its command is held (zero-order hold). Rates whose period is not whole steps of dt are greyed out."
        }
        "latency, ms" => "The controller reads the state this long ago (in whole steps of dt).",
        "rotors that lag (beyond the paper)" => {
            "Four rotors in the plus configuration make (f, M) (SPEC §9): they cannot pull, they have a top speed, their motors lag. f is kept first, then roll and pitch, then yaw; the CSV adds rotor1_speed … rotor4_speed."
        }
        "motor time constant, ms" => "First-order lag of each rotor's speed (0: none).",
        "show what the controller sees" => {
            "Draws the chain as the controller measured it (magenta) beside the true one."
        }
        "rotor top speed, rad/s" => "Each rotor's top speed: T_max = k_f ω_max².",
        "ground station" => {
            "A fixed anchor, a truck driving at constant speed, or a ship heaving on the waves."
        }
        "drag arrows on the links" => "Draws the drag force on each link.",
        // Winch (SPEC §8).
        "elastic tether (stretch and slack)" => {
            "n spring-damper segments instead of the paper's rigid links: they stretch under load and go slack (no tension, drawn pale grey). Restarts the run, at a step its segments are stable at."
        }
        "ground (contact and friction)" => {
            "A ground plane through the anchor: the tether's nodes and the vehicle below it get a spring-damper contact force and Coulomb friction."
        }
        "winch" => {
            "The drum at the anchor: none (fixed length), a reel speed, or a tension it holds where the tether leaves it (a PI loop on the reel speed). Applies live."
        }
        "EA, N (restarts)" => "The elastic tether's axial stiffness EA: segment stiffness EA/l0.",
        "c_A, N s (restarts)" => {
            "The elastic tether's axial damping c_A: segment damping c_A/l0 on the stretch rate."
        }
        "tension at the drum, N" => {
            "The winch's set point: the tension it holds where the tether leaves the drum."
        }
        "reel speed, m/s (+ pays out)" => {
            "The drum's reel-out speed (negative reels in), within max_speed and its acceleration limit."
        }
        "reel in" => "Reels the tether in at 1 m/s (down to min_length).",
        "stop" => "Stops the drum (within its acceleration limit).",
        "pay out" => "Pays the tether out at 1 m/s (up to max_length).",
        // View.
        "follow the quadrotor" => "Keeps the camera's target on the vehicle.",
        "body axes" => "Draws the body axes b1, b2, b3 of the vehicle.",
        "desired path" => {
            "Draws the reference: the desired direction's path (taut) or y_d(t) (flexible)."
        }
        "trail" => "Draws the vehicle's recent path.",
        "thrust arrow" => "Draws the thrust vector u at the vehicle.",
        "shadows" => {
            "Shadows of the tether, its joints and the vehicle straight below them on the ground \
             (the deck of a moving ground station), and the vehicle's drop line with its height \
             ([view] shadows)."
        }
        "axes gizmo" => "The directions e1, e2 and up (−e3) in the view's corner ([view] axes).",
        "scale bar" => "A bar of a round number of metres on the ground ([view] scale_bar).",
        "vehicle size" => {
            "Draws the vehicle 1, 3 or 10 times its true size (0.17 m arms), so that a view of \
             the whole tether still shows its attitude; the frame says \"vehicle ×3\" when not 1 \
             ([view] vehicle_scale, any value in [1, 50] from a file)."
        }
        "1×" | "3×" | "10×" => "The vehicle's drawn size against its true size.",
        "tension colour bar" => "Shows the colour scale of the link tensions in the view.",
        "plot window, s" => "How many seconds of simulated time the live plots show.",
        "reset view" => "The camera back to its default.",
        _ => return None,
    })
}
