//! Criterion micro-benchmarks of the interpolation indices (results in benches/README.md,
//! "## interpolation").
//!
//! - key index build on 3400 random keys and on the 15^3 grid (the leave-one-out loop
//!   rebuilds it ~200 times);
//! - 1e5 key locates (random queries, 10 % outside the hull);
//! - directivity index build on 40 directions, and 1e5 direction locates.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hemiprint::interpolation::{
    DirectionWeights, DirectivityIndex, KeyIndex, KeyWeights, Tetrahedralization,
};

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn random_keys(n: usize) -> Vec<[f64; 3]> {
    let mut rng = Rng(1);
    (0..n)
        .map(|_| {
            [
                -10.0 + 20.0 * rng.uniform(),
                0.003 + 0.005 * rng.uniform(),
                0.4 * rng.uniform(),
            ]
        })
        .collect()
}

fn grid_keys(m: usize) -> Vec<[f64; 3]> {
    let mut keys = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                keys.push([-8.0 + i as f64, 0.003 + 0.0005 * j as f64, 0.03 * k as f64]);
            }
        }
    }
    keys
}

fn key_queries(n: usize) -> Vec<[f64; 3]> {
    let mut rng = Rng(2);
    // The box widened by 1/30 of its range on each side: ~ 10 % of queries fall outside.
    (0..n)
        .map(|_| {
            [
                -10.67 + 21.33 * rng.uniform(),
                0.00283 + 0.00533 * rng.uniform(),
                -0.0133 + 0.4267 * rng.uniform(),
            ]
        })
        .collect()
}

fn directions() -> Vec<[f64; 2]> {
    let mut rng = Rng(3);
    let mut pts = vec![[0.0, 0.0]];
    for ring in 1..=4 {
        let count = 2 + 3 * ring;
        for k in 0..count {
            let theta = 20.0 * ring as f64;
            let phi = std::f64::consts::TAU * (k as f64 + rng.uniform()) / count as f64;
            pts.push([theta * phi.cos(), theta * phi.sin()]);
        }
    }
    pts.truncate(40);
    pts
}

fn benches(c: &mut Criterion) {
    let random = random_keys(3400);
    let grid = grid_keys(15);
    let mut g = c.benchmark_group("key_index_build");
    g.sample_size(20);
    g.bench_function("delaunay3_random_3400", |b| {
        b.iter(|| Tetrahedralization::new(black_box(&random)).unwrap())
    });
    g.bench_function("delaunay3_grid_15^3", |b| {
        b.iter(|| Tetrahedralization::new(black_box(&grid)).unwrap())
    });
    g.bench_function("key_index_random_3400", |b| {
        b.iter(|| KeyIndex::build(black_box(&random)).unwrap())
    });
    g.bench_function("key_index_grid_15^3", |b| {
        b.iter(|| KeyIndex::build(black_box(&grid)).unwrap())
    });
    g.finish();

    let queries = key_queries(100_000);
    let mut g = c.benchmark_group("key_index_locate_1e5");
    g.sample_size(20);
    g.throughput(Throughput::Elements(queries.len() as u64));
    let grid_queries: Vec<[f64; 3]> = queries
        .iter()
        .map(|q| {
            // The random box mapped onto the grid's box (-8..6, 0.003..0.010, 0..0.42).
            [
                -8.0 + (q[0] + 10.0) * 0.7,
                0.003 + (q[1] - 0.003) * 1.4,
                q[2] * 1.05,
            ]
        })
        .collect();
    for (name, keys, queries) in [
        ("random_3400", &random, &queries),
        ("grid_15^3", &grid, &grid_queries),
    ] {
        let index = KeyIndex::build(keys).unwrap();
        let outside = queries
            .iter()
            .filter(|&&q| index.locate(q).outside_hull)
            .count();
        eprintln!(
            "{name}: {outside} of {} queries outside the hull",
            queries.len()
        );
        g.bench_function(name, |b| {
            let mut w = KeyWeights::default();
            b.iter(|| {
                let mut acc = 0.0;
                for &q in queries.iter() {
                    index.locate_into(black_box(q), &mut w);
                    acc += w.weights[0].1;
                }
                acc
            })
        });
    }
    g.finish();

    let dirs = directions();
    let mut g = c.benchmark_group("directivity_index");
    g.bench_function("build_40", |b| {
        b.iter(|| DirectivityIndex::build(black_box(&dirs)).unwrap())
    });
    let index = DirectivityIndex::build(&dirs).unwrap();
    let mut rng = Rng(4);
    let dq: Vec<[f64; 2]> = (0..100_000)
        .map(|_| {
            let theta = 90.0 * rng.uniform();
            let phi = std::f64::consts::TAU * rng.uniform();
            [theta * phi.cos(), theta * phi.sin()]
        })
        .collect();
    g.throughput(Throughput::Elements(dq.len() as u64));
    g.sample_size(20);
    g.bench_function("locate_1e5", |b| {
        let mut w = DirectionWeights::default();
        b.iter(|| {
            let mut acc = 0.0;
            for &q in &dq {
                index.locate_into(black_box(q), &mut w);
                acc += w.weights[0].1;
            }
            acc
        })
    });
    // Directions well inside the coverage only (theta3 < 60 deg): the common case.
    let inside: Vec<[f64; 2]> = dq
        .iter()
        .copied()
        .filter(|p| p[0].hypot(p[1]) < 60.0)
        .chain(dq.iter().map(|p| [p[0] * 0.5, p[1] * 0.5]))
        .take(100_000)
        .collect();
    g.bench_function("locate_1e5_inside", |b| {
        let mut w = DirectionWeights::default();
        b.iter(|| {
            let mut acc = 0.0;
            for &q in &inside {
                index.locate_into(black_box(q), &mut w);
                acc += w.weights[0].1;
            }
            acc
        })
    });
    let outside = dq.iter().filter(|&&q| index.locate(q).outside).count();
    eprintln!(
        "directivity: {outside} of {} queries outside the coverage",
        dq.len()
    );
    g.finish();
}

criterion_group!(interpolation, benches);
criterion_main!(interpolation);
