//! The real binary with `--terrain`: what it loads and logs, and the starts that fail.

use std::process::Command;

use crate::support::dem;
use crate::support::server::Server;

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_airdrop-planner"))
}

#[test]
fn models_load_before_the_server_is_ready_and_the_log_says_what() {
    let server = Server::start(&["--terrain", dem::real("").to_str().unwrap()]);
    let loaded = server.logs().into_iter().find(|line| line.contains("terrain loaded")).expect("a terrain line");
    for figure in ["models=2", "bytes=4113696", "west_deg=-105.9125", "east_deg=40.8333", "load_ms="] {
        assert!(loaded.contains(figure), "{figure}: {loaded}");
    }
    let mut client = server.client();
    assert_eq!(client.get("/readyz").status.as_u16(), 200);
    assert_eq!(client.get("/v1/terrain").json()["features"].as_array().map(Vec::len), Some(2));
}

#[test]
fn the_environment_names_paths_separated_by_colons() {
    let dir = dem::directory("start-env");
    dem::hgt(&dir, "N10E010.hgt", 1201, |_, _| 7);
    let paths = format!("{}:{}", dem::real("rmnp-dem.tif").display(), dir.display());
    let server = Server::start_with_env(&[], &[("AIRDROP_TERRAIN", &paths)]);
    let mut client = server.client();
    let models = client.get("/v1/terrain").json();
    let files: Vec<_> =
        models["features"].as_array().unwrap().iter().map(|f| f["properties"]["file"].clone()).collect();
    assert_eq!(files, ["rmnp-dem.tif", "N10E010.hgt"]);
    let point = client.get("/v1/terrain/elevation?lat_deg=10.5&lon_deg=10.5").json();
    assert_eq!((point["elevation_msl_m"].as_f64(), point["aspect_deg"].as_f64()), (Some(7.0), None));
}

#[test]
fn a_bad_file_or_too_many_bytes_stops_the_start_naming_them() {
    let dir = dem::directory("start-bad");
    let bad = dir.join("broken.tif");
    std::fs::write(&bad, "not a tiff").unwrap();
    let cases = [
        (vec!["--terrain".to_owned(), bad.display().to_string()], "broken.tif: not a readable TIFF".to_owned()),
        (
            vec![
                "--terrain".to_owned(),
                dem::real("srtm_ref.tif").display().to_string(),
                "--terrain-max-bytes".into(),
                "1000000".into(),
            ],
            "--terrain-max-bytes".to_owned(),
        ),
        (vec!["--terrain".to_owned(), dir.join("absent").display().to_string()], "absent: cannot read".to_owned()),
    ];
    for (args, message) in cases {
        let output = binary().args(["--bind", "127.0.0.1:0"]).args(&args).output().expect("run");
        assert_eq!(output.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(&message), "{args:?}: {stderr}");
        assert!(!String::from_utf8_lossy(&output.stdout).contains("listening"), "{args:?} listened");
    }
}
