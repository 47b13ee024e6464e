//! Valid URDFs (PA10, Panda, a prismatic mix, the PA10 without acceleration limits) with
//! structured edits: numbers replaced by NaN/∞/extremes/garbage, joint types swapped, link
//! references redirected, elements removed, duplicated or inserted, text cut short; base and
//! tip links picked from the document. Each document loads or is a `UrdfError`, never a
//! panic; a robot that loads meets the contracts of `aloa_fuzz::check_loaded_robot`.
#![no_main]

use aloa_core::Robot;
use aloa_fuzz::{seed_urdfs, F};
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;

const ATTRS: [&str; 13] = [
    "xyz",
    "rpy",
    "lower",
    "upper",
    "velocity",
    "effort",
    "value",
    "position",
    "radius",
    "length",
    "acceleration",
    "size",
    "name",
];
const TAGS: [&str; 10] = [
    "joint",
    "link",
    "limit",
    "origin",
    "axis",
    "parent",
    "child",
    "collision",
    "aloa:home",
    "aloa:acceleration_limit",
];
const JOINT_TYPES: [&str; 8] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "hinge",
];
const TEXTS: [&str; 10] = [
    "",
    " ",
    "abc",
    "1 2",
    "1 2 3 4",
    "nan nan nan",
    "1e999",
    "--1",
    "0x10",
    "1,5",
];
const SNIPPETS: [&str; 12] = [
    r#"<link name="extra"/>"#,
    r#"<joint name="loop" type="fixed"><parent link="link3"/><child link="link1"/></joint>"#,
    r#"<joint name="float" type="floating"><parent link="base_link"/><child link="extra2"/></joint><link name="extra2"/>"#,
    r#"<collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>"#,
    r#"<collision><origin xyz="0 0 1e308"/><geometry><sphere radius="-1"/></geometry></collision>"#,
    r#"<collision><geometry><capsule radius="0.02" length="nan"/></geometry></collision>"#,
    r#"<aloa:acceleration_limit value="-1"/>"#,
    r#"<aloa:home position="99"/>"#,
    r#"<aloa:home/>"#,
    r#"<limit lower="1" upper="-1" velocity="1" effort="1" acceleration="0"/>"#,
    "<!-- -->",
    "<<&>",
];

#[derive(Arbitrary, Debug)]
enum Value {
    Number(F),
    Triple(F, F, F),
    Text(u8),
}

impl Value {
    fn render(&self) -> String {
        match self {
            Value::Number(f) => format!("{}", f.get()),
            Value::Triple(a, b, c) => format!("{} {} {}", a.get(), b.get(), c.get()),
            Value::Text(k) => TEXTS[*k as usize % TEXTS.len()].to_string(),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Edit {
    /// The value of the `nth` occurrence of an attribute.
    Attr {
        attr: u8,
        nth: u8,
        value: Value,
    },
    JointType {
        nth: u8,
        kind: u8,
    },
    /// A `link="…"` reference (parent or child) pointed at another link, or nowhere.
    LinkRef {
        nth: u8,
        to: u8,
    },
    Remove {
        tag: u8,
        nth: u8,
    },
    Duplicate {
        tag: u8,
        nth: u8,
    },
    Insert {
        at: u16,
        snippet: u8,
    },
    Truncate {
        at: u16,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    seed: u8,
    edits: Vec<Edit>,
    base: Option<u8>,
    tip: Option<u8>,
}

/// Byte ranges of the values of `attr="…"`, in order.
fn attr_values(doc: &str, attr: &str) -> Vec<(usize, usize)> {
    let pat = format!(" {attr}=\"");
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = doc[from..].find(&pat) {
        let start = from + i + pat.len();
        let Some(len) = doc[start..].find('"') else {
            break;
        };
        out.push((start, start + len));
        from = start + len;
    }
    out
}

/// Byte range of the `nth` `<tag …>` element (self-closing or up to its `</tag>`).
fn element(doc: &str, tag: &str, nth: usize) -> Option<(usize, usize)> {
    let open = format!("<{tag}");
    let mut starts = Vec::new();
    let mut from = 0;
    while let Some(i) = doc[from..].find(&open) {
        let s = from + i;
        let next = doc[s + open.len()..].chars().next();
        if matches!(next, Some(' ' | '>' | '/' | '\n')) {
            starts.push(s);
        }
        from = s + open.len();
    }
    if starts.is_empty() {
        return None;
    }
    let s = starts[nth % starts.len()];
    let gt = s + doc[s..].find('>')?;
    if doc[..gt].ends_with('/') {
        return Some((s, gt + 1));
    }
    let close = format!("</{tag}>");
    let e = gt + doc[gt..].find(&close)? + close.len();
    Some((s, e))
}

fn boundary(doc: &str, at: usize) -> usize {
    let mut at = at % (doc.len() + 1);
    while !doc.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(doc: &mut String, edit: &Edit) {
    match edit {
        Edit::Attr { attr, nth, value } => {
            let spans = attr_values(doc, ATTRS[*attr as usize % ATTRS.len()]);
            if let Some(&(s, e)) = spans.get(*nth as usize % spans.len().max(1)) {
                doc.replace_range(s..e, &value.render());
            }
        }
        Edit::JointType { nth, kind } => {
            let spans = attr_values(doc, "type");
            if let Some(&(s, e)) = spans.get(*nth as usize % spans.len().max(1)) {
                doc.replace_range(s..e, JOINT_TYPES[*kind as usize % JOINT_TYPES.len()]);
            }
        }
        Edit::LinkRef { nth, to } => {
            let refs = attr_values(doc, "link");
            let names: Vec<String> = attr_values(doc, "name")
                .into_iter()
                .map(|(s, e)| doc[s..e].to_string())
                .collect();
            if let Some(&(s, e)) = refs.get(*nth as usize % refs.len().max(1)) {
                let target = names
                    .get(*to as usize % (names.len() + 1))
                    .cloned()
                    .unwrap_or_else(|| "nowhere".into());
                doc.replace_range(s..e, &target);
            }
        }
        Edit::Remove { tag, nth } => {
            if let Some((s, e)) = element(doc, TAGS[*tag as usize % TAGS.len()], *nth as usize) {
                doc.replace_range(s..e, "");
            }
        }
        Edit::Duplicate { tag, nth } => {
            if let Some((s, e)) = element(doc, TAGS[*tag as usize % TAGS.len()], *nth as usize) {
                let copy = doc[s..e].to_string();
                doc.insert_str(e, &copy);
            }
        }
        Edit::Insert { at, snippet } => {
            let at = boundary(doc, *at as usize);
            doc.insert_str(at, SNIPPETS[*snippet as usize % SNIPPETS.len()]);
        }
        Edit::Truncate { at } => {
            let at = boundary(doc, *at as usize);
            doc.truncate(at);
        }
    }
}

fuzz_target!(|input: Input| {
    let seeds = seed_urdfs();
    let mut doc = seeds[input.seed as usize % seeds.len()].clone();
    for edit in input.edits.iter().take(16) {
        apply(&mut doc, edit);
    }
    let names: Vec<String> = attr_values(&doc, "name")
        .into_iter()
        .map(|(s, e)| doc[s..e].to_string())
        .collect();
    // An index past the names asks for a link that does not exist.
    let pick = |k: Option<u8>| {
        k.map(|k| {
            names
                .get(k as usize % (names.len() + 1))
                .cloned()
                .unwrap_or_else(|| "missing".into())
        })
    };
    let (base, tip) = (pick(input.base), pick(input.tip));
    if let Ok(robot) = Robot::from_urdf_str(&doc, base.as_deref(), tip.as_deref()) {
        aloa_fuzz::check_loaded_robot(&robot);
    }
});
