use tetherquad::physics::run::run_group;
use tetherquad::physics::scenario::Scenario;
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let lanes = std::env::args().nth(2).is_some();
    let d = "[0.3, 0.0, 1.0]";
    let text = format!(
        "[quadrotor]\nmass = 0.755\ninertia = [0.0043, 0.0043, 0.0080]\n[tether]\nlinks = {n}\nmass = 0.3\nlength = 5.0\n[initial]\ndirections = [{}]\n[controller]\nmode = \"none\"\nmodel = \"full\"\n[simulation]\ndt = 0.001\nduration = 1.0\n",
        vec![d; n].join(", ")
    );
    let sc = Scenario::from_toml(&text).unwrap();
    let g = [&sc, &sc, &sc, &sc];
    let mut count = 0;
    if lanes {
        run_group::<tetherquad::physics::controller::ControllerError>(&g, 1000, |_, _| {
            count += 1;
            Ok(())
        });
    } else {
        for s in g {
            tetherquad::physics::run::run::<tetherquad::physics::controller::ControllerError>(
                s,
                1000,
                |_| {
                    count += 1;
                    Ok(())
                },
            )
            .unwrap();
        }
    }
    println!("{count}");
}
