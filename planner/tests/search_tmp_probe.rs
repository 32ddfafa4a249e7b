mod search_common;
use locoman_planner::search::*;
use search_common::*;
#[test]
fn probe() {
    for (name, world) in [("door", door_world(false)), ("panel", door_world(true)), ("valve", valve_world())] {
        for free in [FreeComponents::Keep, FreeComponents::UniformObjects] {
            let mut ext = vec![];
            for seed in 0..12 {
                let s = SearchSettings { seed, goal_free: free, max_extensions: 20000, ..Default::default() };
                let r = Planner::new(world.problem(), &world, s).unwrap().run(SearchControl::new()).unwrap();
                ext.push(if r.solved() { r.stats.extensions } else { 99999 });
            }
            ext.sort();
            println!("{name} {free:?}: median {} max {} all {:?}", ext[6], ext[11], ext);
        }
    }
}
