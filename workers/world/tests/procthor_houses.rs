//! Every ProcTHOR house in `../shared/data/procthor/houses/` imports, with room, container and
//! object counts that match the JSON (counted here independently of the importer's rules).
use foresight_world::procthor;
use std::path::PathBuf;

fn shared_data() -> PathBuf {
    std::env::var_os("FORESIGHT_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"))
        .join("data")
}

/// Id prefixes of top-level ProcTHOR objects that are receptacles (written out by hand from
/// the houses, so that the importer's type mapping is checked, not reused).
const RECEPTACLE_PREFIXES: &[&str] = &[
    "ArmChair_211",
    "Armchair",
    "Armchair_201",
    "Armchair_202",
    "Armchair_212",
    "Armchair_221",
    "Bed",
    "Bed_12",
    "Bed_13",
    "Bed_2",
    "Bed_21",
    "Bed_7",
    "Bed_9",
    "Box",
    "Cart",
    "Chair",
    "Chair_001",
    "Chair_002",
    "Chair_201",
    "Chair_205",
    "Chair_212",
    "Chair_213",
    "Chair_221",
    "Chair_301",
    "Chair_311",
    "CountertopCx",
    "CountertopIslandx",
    "CountertopIx",
    "CountertopLx",
    "Desk",
    "DiningTable",
    "Dining_Table_201",
    "Dining_Table_21",
    "Dining_Table_211",
    "Dining_Table_221",
    "Dresser",
    "Fridge",
    "LaundryHamper",
    "RoboTHOR_bed_kritter",
    "RoboTHOR_chair_antnas",
    "RoboTHOR_chair_mella",
    "RoboTHOR_dining_table_extendable",
    "RoboTHOR_dining_table_jokkmokk_v",
    "RoboTHOR_hemnes_day_bed",
    "RoboTHOR_office_chair_volmar",
    "RoboTHORarmchairekenasv",
    "RoboTHORbedhemnes",
    "RoboTHORbedkritter",
    "RoboTHORchairjokkmokkv",
    "RoboTHORdeskalve",
    "RoboTHORdeskfjallbov",
    "RoboTHORdiningtableextendable",
    "RoboTHORdiningtablejokkmokkv",
    "RoboTHORdiningtableliatorp",
    "RoboTHORdresserrastv",
    "RoboTHORhemnesdaybed",
    "RoboTHORsidetablefornbro",
    "RoboTHORsofaalrid",
    "Safe",
    "ShelvingUnit",
    "SideTable",
    "Sink_15",
    "Sink_19",
    "Sink_20",
    "Sink_26",
    "Sofa",
    "Sofa_201",
    "Sofa_221",
    "Stool",
    "TVStand",
    "TV_Stand_201",
    "TV_Stand_203",
    "TV_Stand_211",
    "TV_Stand_221",
    "Toilet",
    "bin",
];

fn letters(s: &str) -> String {
    s.chars().filter(|c| c.is_ascii_alphabetic()).collect()
}

fn prefix(id: &str) -> &str {
    id.split('|').next().unwrap_or(id)
}

/// Whether the child's id prefix, letters only and ignoring case (`pillow_17` → `pillow`),
/// names one of ALFRED's pickable types.
fn pickable(id: &str) -> bool {
    let alfred: serde_json::Value = serde_json::from_slice(
        &std::fs::read(shared_data().join("alfred/receptacle_objects.json")).unwrap(),
    )
    .unwrap();
    let types: Vec<&str> = alfred["object_types"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v.as_str())
        .collect();
    let placeable = alfred["receptacle_objects"]
        .as_object()
        .unwrap()
        .values()
        .flat_map(|v| v.as_array().unwrap().iter().filter_map(|o| o.as_str()))
        .any(|o| o.eq_ignore_ascii_case(&letters(prefix(id))));
    types
        .iter()
        .any(|t| t.eq_ignore_ascii_case(&letters(prefix(id))))
        && placeable
}

#[test]
fn every_house_imports_with_matching_counts() {
    let dir = shared_data().join("procthor/houses");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (set FORESIGHT_SHARED to the shared/ folder)",
                dir.display()
            )
        })
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 20);
    for f in files {
        let raw: serde_json::Value = serde_json::from_slice(&std::fs::read(&f).unwrap()).unwrap();
        let (env, _) =
            procthor::import(&f, 0, 0).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        env.validate().unwrap();
        let objects = raw["objects"].as_array().unwrap();
        let receptacles: Vec<&serde_json::Value> = objects
            .iter()
            .filter(|o| RECEPTACLE_PREFIXES.contains(&prefix(o["id"].as_str().unwrap())))
            .collect();
        let children = receptacles
            .iter()
            .flat_map(|o| o["children"].as_array().into_iter().flatten())
            .filter(|c| pickable(c["id"].as_str().unwrap()))
            .count();
        let interior_doors = raw["doors"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| d["room0"] != d["room1"])
            .count();
        // Empty walls come in pairs (one per side); each pair is one open passage.
        let empty_walls = raw["walls"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|w| w["empty"] == true)
            .count();
        let interior_doors = interior_doors + empty_walls / 2;
        let name = f.display();
        assert_eq!(
            env.rooms.len(),
            raw["rooms"].as_array().unwrap().len(),
            "{name}: rooms"
        );
        assert_eq!(env.doors.len(), interior_doors, "{name}: doors");
        assert_eq!(
            env.containers.len(),
            receptacles.len(),
            "{name}: containers"
        );
        assert_eq!(env.objects.len(), children, "{name}: objects");
        let n = env.tasks.tasks.len();
        assert!(n <= 200 && n > 0, "{name}: {n} tasks");
    }
}
