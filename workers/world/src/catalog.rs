//! The home domain's vocabulary: which object types are pickable, which receptacle types take
//! which objects (derived from ALFRED and ProcTHOR by `scripts/derive-home-catalog.py`), the
//! furniture each room type gets, and the mapping from ProcTHOR's asset ids to types.
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// Containers in homes hold at most this many objects.
pub const HOME_CAPACITY: u32 = 7;

/// One receptacle type of the compatibility table.
#[derive(Debug, Clone, Deserialize)]
pub struct ReceptacleEntry {
    /// ALFRED's name for it, where ALFRED has it.
    pub alfred_name: Option<String>,
    /// Object types that may go in/on it, with placement weights.
    pub objects: BTreeMap<String, f64>,
}

/// The compatibility table.
#[derive(Debug, Clone, Deserialize)]
pub struct HomeCatalog {
    /// Where the table came from.
    pub source: String,
    /// Every type name of ALFRED and of ProcTHOR's receptacle table.
    pub known_types: Vec<String>,
    /// Object types the robot can pick up (ALFRED types placeable on some receptacle).
    pub pickable: Vec<String>,
    /// Receptacle types and what they take.
    pub receptacles: BTreeMap<String, ReceptacleEntry>,
}

impl HomeCatalog {
    /// Whether objects of this type can be picked up.
    pub fn is_pickable(&self, object_type: &str) -> bool {
        self.pickable
            .binary_search_by(|p| p.as_str().cmp(object_type))
            .is_ok()
    }

    /// Whether this type is a receptacle we turn into a container.
    pub fn is_receptacle(&self, t: &str) -> bool {
        self.receptacles.contains_key(t)
    }

    /// Whether an object of type `object` may go in/on a receptacle of type `receptacle`.
    pub fn compatible(&self, object: &str, receptacle: &str) -> bool {
        self.receptacles
            .get(receptacle)
            .is_some_and(|r| r.objects.contains_key(object))
    }
}

/// The committed table, parsed once.
pub fn home_catalog() -> &'static HomeCatalog {
    static CATALOG: OnceLock<HomeCatalog> = OnceLock::new();
    CATALOG.get_or_init(|| {
        serde_json::from_str(include_str!("../data/home-catalog.json"))
            .expect("the committed home catalog parses")
    })
}

/// Object types that get dirty and can be washed (ALFRED's dirtyable types).
pub const WASHABLE: &[&str] = &[
    "Bowl",
    "ButterKnife",
    "Cloth",
    "Cup",
    "DishSponge",
    "Fork",
    "Kettle",
    "Knife",
    "Ladle",
    "Mug",
    "Pan",
    "Plate",
    "Pot",
    "Spatula",
    "Spoon",
];
/// Object types that can hold a liquid (ALFRED's canFillWithLiquid types).
pub const FILLABLE: &[&str] = &[
    "Bottle",
    "Bowl",
    "Cup",
    "Kettle",
    "Mug",
    "Pot",
    "WateringCan",
    "WineBottle",
];
/// Object types that can be sliced (ALFRED's sliceable types).
pub const SLICABLE: &[&str] = &["Apple", "Bread", "Egg", "Lettuce", "Potato", "Tomato"];
/// Object types that are themselves receptacles (ALFRED's movable receptacles).
pub const MOVABLE_RECEPTACLES: &[&str] = &["Bowl", "Box", "Cup", "Mug", "Pan", "Plate", "Pot"];

/// Types ProcTHOR houses use beyond ALFRED's and its receptacle table's: known, skipped.
const KNOWN_OTHER: &[&str] = &[
    "Bathtub",
    "Blinds",
    "Bottle",
    "Curtains",
    "DeskLamp",
    "Desktop",
    "DogBed",
    "Doorframe",
    "Doorway",
    "Dumbbell",
    "Faucet",
    "FloorLamp",
    "GarbageBag",
    "HousePlant",
    "LightSwitch",
    "Mirror",
    "Painting",
    "Poster",
    "RoomDecor",
    "ShowerCurtain",
    "ShowerDoor",
    "ShowerGlass",
    "ShowerHead",
    "StoveKnob",
    "TableTopDecor",
    "Television",
    "TeddyBear",
    "Window",
    "WashingMachine",
    "ClothesDryer",
    "LaundryHamperLid",
    "PaperTowelRoll",
    "ScrubBrush",
    "Plunger",
    "BaseballBat",
    "BasketBall",
    "Footstool",
    "Boots",
];

/// Lowercase letters only: `Dining_Table_221` → `diningtable`, `RoboTHOR_bed_kritter` → `bedkritter`.
fn squash(raw: &str) -> String {
    let s: String = raw
        .chars()
        .filter(|c| c.is_ascii_alphabetic())
        .collect::<String>()
        .to_ascii_lowercase();
    s.strip_prefix("robothor").map(str::to_string).unwrap_or(s)
}

/// Keyword → type, tried in order (longer, more specific keywords first).
const KEYWORDS: &[(&str, &str)] = &[
    ("walldecor", "Painting"),
    ("painting", "Painting"),
    ("dogbed", "DogBed"),
    ("daybed", "Bed"),
    ("garbagebag", "GarbageBag"),
    ("garbagecan", "GarbageCan"),
    ("bin", "GarbageCan"),
    ("diningtable", "DiningTable"),
    ("coffeetable", "CoffeeTable"),
    ("sidetable", "SideTable"),
    ("tvstand", "TVStand"),
    ("television", "Television"),
    ("countertop", "CounterTop"),
    ("armchair", "ArmChair"),
    ("officechair", "Chair"),
    ("chair", "Chair"),
    ("floorlamp", "FloorLamp"),
    ("desklamp", "DeskLamp"),
    ("houseplant", "HousePlant"),
    ("laundryhamper", "LaundryHamper"),
    ("shelvingunit", "ShelvingUnit"),
    ("washingmachine", "WashingMachine"),
    ("basketball", "BasketBall"),
    ("baseballbat", "BaseballBat"),
    ("toiletpaperhanger", "ToiletPaperHanger"),
    ("toiletpaper", "ToiletPaper"),
    ("handtowelholder", "HandTowelHolder"),
    ("towelholder", "TowelHolder"),
    ("bathroomfaucet", "Faucet"),
    ("faucet", "Faucet"),
    ("pillow", "Pillow"),
    ("dresser", "Dresser"),
    ("desk", "Desk"),
    ("sofa", "Sofa"),
    ("bed", "Bed"),
    ("sink", "Sink"),
];

/// Every type name we know: ALFRED's pickables, our receptacles and the known others.
fn is_known_exact(t: &str) -> bool {
    let c = home_catalog();
    c.known_types
        .binary_search_by(|k| k.as_str().cmp(t))
        .is_ok()
        || KNOWN_OTHER.contains(&t)
}

/// The canonical type of a ProcTHOR object from its id (e.g. `Dresser|4|0`,
/// `Houseplant_6|4|3|0`) and asset id; `None` when we do not know it.
pub fn canonical_type(id: &str, asset_id: &str) -> Option<String> {
    let prefix = id.split('|').next().unwrap_or(id);
    if is_known_exact(prefix) {
        return Some(prefix.to_string());
    }
    for raw in [prefix, asset_id] {
        let squashed = squash(raw);
        // An exact match ignoring case and separators first (`Basketball` → `BasketBall`).
        let c = home_catalog();
        let exact = c
            .known_types
            .iter()
            .map(String::as_str)
            .chain(KNOWN_OTHER.iter().copied())
            .find(|t| t.to_ascii_lowercase() == squashed);
        if let Some(t) = exact {
            return Some(t.to_string());
        }
        if let Some((_, t)) = KEYWORDS.iter().find(|(k, _)| squashed.contains(k)) {
            return Some(t.to_string());
        }
    }
    None
}

/// Splits a CamelCase type into lowercase words: `AlarmClock` → `alarm clock`, `TVStand` →
/// `tv stand`.
pub fn generic_name(t: &str) -> String {
    // Every scene graph names every node: walk the characters without collecting them.
    let mut out = String::with_capacity(t.len() + 4);
    let mut chars = t.chars().peekable();
    let mut previous: Option<char> = None;
    while let Some(c) = chars.next() {
        let boundary = previous.is_some()
            && c.is_ascii_uppercase()
            && (previous.is_some_and(|p| p.is_ascii_lowercase())
                || chars.peek().is_some_and(|n| n.is_ascii_lowercase()));
        if boundary {
            out.push(' ');
        }
        out.push(c.to_ascii_lowercase());
        previous = Some(c);
    }
    out
}

/// Room types of generated homes and of ProcTHOR houses.
pub const HOME_ROOM_TYPES: [&str; 4] = ["Kitchen", "LivingRoom", "Bedroom", "Bathroom"];

/// Every type name the home domain knows (ALFRED's, ProcTHOR's receptacles and the few
/// others the importer recognises), in the catalog's order.
pub fn all_home_types() -> Vec<&'static str> {
    home_catalog()
        .known_types
        .iter()
        .map(String::as_str)
        .chain(KNOWN_OTHER.iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_types_of_procthor_ids() {
        let cases = [
            ("Dresser|4|0", "Dresser_315_1", Some("Dresser")),
            ("Houseplant_6|4|3|0", "Houseplant_6", Some("HousePlant")),
            (
                "Dining_Table_221|6|2",
                "Dining_Table_221_1",
                Some("DiningTable"),
            ),
            ("CountertopCx|6|0", "Countertop_C_8x6", Some("CounterTop")),
            ("RoboTHORbedhemnes|4|2", "RoboTHOR_bed_hemnes", Some("Bed")),
            (
                "RoboTHOR_hemnes_day_bed|4|2",
                "RoboTHOR_hemnes_day_bed",
                Some("Bed"),
            ),
            ("bin|3|1", "bin_1", Some("GarbageCan")),
            ("Basketball|4|5", "Basketball_1", Some("BasketBall")),
            (
                "Wall_Decor_Photo_1|5|2",
                "Wall_Decor_Photo_1",
                Some("Painting"),
            ),
            ("Sink_15|5|0", "Sink_15", Some("Sink")),
            (
                "Bathroom_Faucet_15|5|0|1",
                "Bathroom_Faucet_15",
                Some("Faucet"),
            ),
            ("TV_Stand_201|7|0", "TV_Stand_201_1", Some("TVStand")),
            ("Toaster|6|3", "Toaster_20", Some("Toaster")),
            ("Zorblax|1|1", "Zorblax_3", None),
        ];
        for (id, asset, want) in cases {
            assert_eq!(canonical_type(id, asset).as_deref(), want, "{id}");
        }
    }

    #[test]
    fn generic_names() {
        assert_eq!(generic_name("AlarmClock"), "alarm clock");
        assert_eq!(generic_name("TVStand"), "tv stand");
        assert_eq!(generic_name("CD"), "cd");
    }

    #[test]
    fn catalog_has_alfred_pickables() {
        let c = home_catalog();
        assert_eq!(c.pickable.len(), 56);
        assert!(c.is_pickable("Apple") && !c.is_pickable("Bed"));
        assert!(c.compatible("Apple", "CounterTop"));
        assert!(!c.compatible("Pillow", "Toilet"));
    }
}
