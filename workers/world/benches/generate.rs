//! Generation benchmarks: a 14-room home and a large restaurant, each including the
//! occupancy grid, access poses, all-pairs move costs and the task distribution.
use criterion::{criterion_group, criterion_main, Criterion};
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};

fn generation(c: &mut Criterion) {
    let mut g = c.benchmark_group("generate");
    g.sample_size(20);
    g.bench_function("home-14-rooms", |b| {
        b.iter(|| home::generate(42, HomeSettings { rooms: Some(14) }).unwrap())
    });
    g.bench_function("restaurant-default", |b| {
        b.iter(|| {
            restaurant::generate(42, RestaurantSettings::default(), LayoutSource::Procedural)
                .unwrap()
        })
    });
    g.bench_function("restaurant-large", |b| {
        b.iter(|| {
            restaurant::generate(42, RestaurantSettings::large(), LayoutSource::Procedural).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
