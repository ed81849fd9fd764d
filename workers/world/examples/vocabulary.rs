//! Prints every node name a scene graph can carry, one per line: the input of
//! `scripts/make-vocab.sh`, which embeds them with all-MiniLM-L6-v2.
fn main() {
    for name in foresight_world::scene_graph::vocabulary() {
        println!("{name}");
    }
}
