//! What the README promises: the install command and every CSV column.

#[test]
fn the_readmes_install_command_updates_the_package_lists_first() {
    let readme =
        std::fs::read_to_string(format!("{}/README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let installs: Vec<&str> = readme
        .lines()
        .filter(|l| l.contains("apt-get install"))
        .collect();
    assert!(!installs.is_empty());
    for l in installs {
        let (update, install) = (l.find("apt-get update"), l.find("apt-get install"));
        assert!(
            update.is_some_and(|u| install.is_some_and(|i| u < i)),
            "a fresh Debian machine has no package lists: {l}"
        );
    }
}

/// The README's CSV table names every column of the header, in order (the
/// link columns as `link1_x` … `linkN_z`), so it cannot go stale.
#[test]
fn the_readme_lists_every_csv_column() {
    let readme =
        std::fs::read_to_string(format!("{}/README.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let table = readme
        .split("<!-- csv-columns")
        .nth(1)
        .and_then(|t| t.split("<!-- /csv-columns -->").next())
        .expect("the README's CSV table");
    let mut listed = Vec::new();
    for row in table.lines().filter(|l| l.starts_with("| `")) {
        let cell = row.split('|').nth(1).unwrap();
        let names: Vec<&str> = cell.split('`').skip(1).step_by(2).collect();
        match names[..] {
            ["r11", "r33"] => {
                listed.extend((1..=3).flat_map(|r| (1..=3).map(move |c| format!("r{r}{c}"))))
            }
            ["link1_x", "linkN_z"] => listed.push("LINKS".to_string()),
            ["stretch1", "stretchN"] => listed.push("STRETCH".to_string()),
            ["rotor1_speed", "rotor4_speed"] => listed.push("ROTORS".to_string()),
            _ => listed.extend(names.iter().map(|n| n.to_string())),
        }
    }
    let mut header: Vec<String> = tetherquad::csv::COLUMNS
        .iter()
        .map(|c| c.to_string())
        .collect();
    header.push("LINKS".into());
    header.extend(tetherquad::csv::EXTRA_COLUMNS.iter().map(|c| c.to_string()));
    header.extend(
        tetherquad::csv::TETHER_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    header.push("STRETCH".into());
    // The optional columns of SPEC §9, in the order they come.
    header.extend(
        tetherquad::csv::SENSOR_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    header.push("ROTORS".into());
    // Beyond the paper: the landing rule's flag, the integral action's state.
    header.push("disarmed".into());
    header.extend(
        tetherquad::csv::INTEGRAL_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    assert_eq!(listed, header);
    let all = tetherquad::csv::header_with(
        2,
        tetherquad::csv::Optional {
            sensors: true,
            rotors: 4,
            landing: true,
            integral: true,
        },
    );
    assert!(
        all.trim_end().ends_with(
            "stretch2,meas_err_x,meas_err_R,rotor1_speed,rotor2_speed,rotor3_speed,rotor4_speed,disarmed,integral_x,integral_y,integral_z"
        ),
        "{all}"
    );
}
