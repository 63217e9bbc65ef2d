//! Benchmarks of the GRIB2 reader: the profile at one point of the GFS file (3.8 MB, 307
//! messages, global 2.5 degree grid) and of the NAM file (1.2 MB, Lambert grid), from the file's
//! bytes to the profile (the walk over its sections, the choice of fields, the decoding of each
//! at four grid points): `cargo bench --bench forecast`.

use std::hint::black_box;

use airdrop_planner::forecast;
use criterion::{Criterion, criterion_group, criterion_main};

const GFS: &[u8] = include_bytes!("../tests/data/forecasts/gfs.t12z.pgrbf120.2p5deg.grib2");
const NAM: &[u8] = include_bytes!("../tests/data/forecasts/nam.t00z.awp21100.tm00.grib2");

fn profiles(c: &mut Criterion) {
    let mut group = c.benchmark_group("forecast/profile");
    group.sample_size(20);
    for (name, bytes, point) in [("gfs", GFS, (51.4, -0.9)), ("nam", NAM, (39.74, -104.99))] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let plan = forecast::plan(black_box(bytes), point, None).expect("a plan");
                let profile = plan.read(bytes, |_| Ok::<(), ()>(())).expect("no stop").expect("a profile");
                black_box(profile)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, profiles);
criterion_main!(benches);
