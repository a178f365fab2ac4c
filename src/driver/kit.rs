//! The run cache: what `simulate` needs from a file's elaboration to fly
//! its scenarios again without elaborating it again — each supervisor a run
//! used (the automaton) and, for a team, its move rule.
//!
//! A team's supervisor takes seconds to synthesise and its move rule to
//! tabulate, every time; a user trying starts one after the other waits
//! for that each time, on an unchanged file. So after a full elaboration
//! `simulate` stores a *kit* under a key made from everything the
//! supervisors depend on, and the next `simulate` of the same input reads
//! it instead:
//!
//! - the key is the SHA-256 of the cache's tool identity (the binary's
//!   version and build, [`RunCache::tool`]: an entry made by another sctc
//!   is never read), the file's name and text, and the state limit
//!   (`--max-states`: a lower limit must fail as it would without the
//!   cache). The imported files' texts are in the kit, as a digest checked
//!   after the imports are read again: a changed import is a miss;
//! - a hit elaborates the file *lightly* ([`model::elaborate_light`]): the
//!   design, the controllers' certificates, the formations and the
//!   scenarios as always, no automaton computed and no check run; the kit's
//!   supervisors and rules take their places. What the light elaboration
//!   skips was computed and checked by the full one the kit came from, on
//!   the same text;
//! - a kit holds only what drives runs: supervisors (`supervisor S = ...`;
//!   a specification drives only by a passing check, which a light
//!   elaboration does not run, so runs under one are never cached), and
//!   the kit grows with each supervisor a later run uses;
//! - the bytes are checked on every read (a CRC-32 over the whole entry,
//!   then every structure by its decoder): a damaged entry is a miss,
//!   never a wrong run.
//!
//! The library decides what goes in and out; where the bytes live is the
//! caller's ([`RunCache`]: the binary's folder, `cli::cache`).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use sha2::{Digest, Sha256};

use crate::des::codec::{self, DecodeError, Reader};
use crate::diagnostics::{Diagnostic, SourceFile};
use crate::formation::TeamPolicy;
use crate::model::{self, Loader, Model, ScenarioSpec};

/// Where kits are kept, by key. Storing may fail silently: a cache that
/// cannot write costs time, never a result.
pub trait RunCache {
    /// The identity of the sctc that reads and writes the entries (version
    /// and build).
    fn tool(&self) -> &str;
    fn load(&self, key: &str) -> Option<Vec<u8>>;
    fn store(&self, key: &str, bytes: &[u8]);
}

/// No cache: every `simulate` elaborates its file.
pub struct NoCache;

impl RunCache for NoCache {
    fn tool(&self) -> &str {
        ""
    }
    fn load(&self, _: &str) -> Option<Vec<u8>> {
        None
    }
    fn store(&self, _: &str, _: &[u8]) {}
}

/// How a `simulate` used the cache.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CacheUse {
    /// There is none ([`NoCache`]).
    Off,
    /// The supervisors came from a kit: the file was elaborated lightly.
    Hit,
    /// The file was elaborated in full and a kit stored (or not: nothing a
    /// run used can be cached).
    Miss { stored: bool },
}

const KIT_MAGIC: &[u8; 8] = b"SCTCKIT1";

/// The key of `file` elaborated within `max_states`, by the sctc `tool`.
pub fn key(tool: &str, file: &SourceFile, max_states: usize) -> String {
    let mut h = Sha256::new();
    for part in [
        b"sctc run cache\0".as_slice(),
        tool.as_bytes(),
        file.name.as_bytes(),
        file.text.as_bytes(),
    ] {
        h.update((part.len() as u64).to_le_bytes());
        h.update(part);
    }
    h.update((max_states as u64).to_le_bytes());
    hex(&h.finalize())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The digest of the files imports read, in order.
fn imports_digest(files: &[Arc<SourceFile>]) -> [u8; 32] {
    let mut h = Sha256::new();
    for f in files {
        for part in [f.name.as_bytes(), f.text.as_bytes()] {
            h.update((part.len() as u64).to_le_bytes());
            h.update(part);
        }
    }
    h.finalize().into()
}

/// A kit: the digest of the imports it was made with, and per supervisor
/// its encoded entry (origin, automaton, and for a team its formation and
/// move rule), decoded only when a run uses it.
#[derive(Default)]
pub(crate) struct Kit {
    imports: [u8; 32],
    entries: BTreeMap<String, Vec<u8>>,
}

/// One supervisor of a kit, decoded.
struct Entry {
    origin: String,
    automaton: crate::des::Automaton,
    /// A team's: the formation, whether the supervisor is its modular one,
    /// and the rule's bytes (decoded against the formation's plants).
    team: Option<(String, bool, Vec<u8>)>,
}

impl Kit {
    pub(crate) fn decode(bytes: &[u8]) -> Result<Kit, DecodeError> {
        let bad = |w: &str| DecodeError(format!("not a run kit: {w}"));
        let mut r = Reader { rest: bytes };
        if r.take(KIT_MAGIC.len())? != KIT_MAGIC {
            return Err(bad("wrong header"));
        }
        let crc = r.u32()?;
        if crc32fast::hash(r.rest) != crc {
            return Err(bad("damaged (checksum)"));
        }
        let imports: [u8; 32] = r.take(32)?.try_into().expect("32 bytes");
        let n = r.count(8)?;
        let mut entries = BTreeMap::new();
        for _ in 0..n {
            let name = r.string()?;
            let len = r.u64()? as usize;
            let body = r.take(len)?.to_vec();
            entries.insert(name, body);
        }
        if !r.rest.is_empty() {
            return Err(bad("bytes after the entries"));
        }
        Ok(Kit { imports, entries })
    }

    pub(crate) fn encode(&self) -> Vec<u8> {
        let mut payload = Vec::new();
        payload.extend_from_slice(&self.imports);
        payload.extend_from_slice(&(self.entries.len() as u32).to_le_bytes());
        for (name, body) in &self.entries {
            payload.extend_from_slice(&(name.len() as u32).to_le_bytes());
            payload.extend_from_slice(name.as_bytes());
            payload.extend_from_slice(&(body.len() as u64).to_le_bytes());
            payload.extend_from_slice(body);
        }
        let mut out = Vec::with_capacity(payload.len() + 12);
        out.extend_from_slice(KIT_MAGIC);
        out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// The head of `name`'s entry — its team (formation, modular), if it
    /// has one — and the rest of the entry.
    fn head(&self, name: &str) -> Option<(Option<(String, bool)>, Reader<'_>)> {
        let mut r = Reader {
            rest: self.entries.get(name)?,
        };
        let team = match r.u8().ok()? {
            0 => None,
            1 => Some((r.string().ok()?, r.u8().ok()? == 1)),
            _ => return None,
        };
        Some((team, r))
    }

    fn entry(&self, name: &str) -> Option<Entry> {
        let (team, mut r) = self.head(name)?;
        let origin = r.string().ok()?;
        let (automaton, rest) = codec::decode_prefix(r.rest).ok()?;
        Some(Entry {
            origin,
            automaton,
            team: team.map(|(f, m)| (f, m, rest.to_vec())),
        })
    }

    /// Whether the kit holds what each run of `plan` needs.
    fn covers(&self, plan: &[ScenarioSpec]) -> bool {
        plan.iter().all(|sc| {
            self.entries.contains_key(&sc.supervisor)
                && (sc.formation.is_none() || self.team_of(&sc.supervisor).is_some())
        })
    }

    /// The formation of `name`'s rule, when the entry has one.
    fn team_of(&self, name: &str) -> Option<String> {
        self.head(name)?.0.map(|(f, _)| f)
    }

    /// The light model of `file` with the kit's supervisors, or `None` when
    /// the kit does not fit (an import changed, an entry does not decode):
    /// then the caller elaborates in full.
    pub(crate) fn model(
        &self,
        file: &Arc<SourceFile>,
        budget: &crate::des::Budget,
        loader: &Loader,
    ) -> Option<Model> {
        let mut provided = BTreeMap::new();
        let mut teams = Vec::new();
        for name in self.entries.keys() {
            let e = self.entry(name)?;
            provided.insert(
                name.clone(),
                model::Provided {
                    automaton: e.automaton,
                    origin: e.origin,
                },
            );
            if let Some(t) = e.team {
                teams.push((name.clone(), t));
            }
        }
        let log = Arc::new(Mutex::new(Vec::new()));
        let logged = loader.logged(log.clone());
        let mut model = super::on_elaboration_stack(|| {
            let ast = crate::syntax::parse(file).ok()?;
            model::elaborate_light(file, &ast, *budget, &logged, provided).ok()
        })?;
        let read = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
        if imports_digest(&read) != self.imports {
            return None;
        }
        for (name, (formation, modular, rule)) in teams {
            let f = model.formation(&formation)?;
            let radix: Vec<u64> = f
                .model
                .plants
                .iter()
                .map(|p| p.automaton().num_states() as u64)
                .collect();
            let (policy, rest) = TeamPolicy::decode_prefix(&rule, &radix).ok()?;
            if !rest.is_empty() {
                return None;
            }
            f.seed_policy(&name, modular, Arc::new(policy));
            if modular {
                model.modular.insert(name, formation);
            }
        }
        Some(model)
    }

    /// Adds what the runs of `plan` used in `model` (fully elaborated, its
    /// imports `read`): each supervisor, and a team's move rule. Returns
    /// whether anything was added.
    fn add(&mut self, model: &Model, plan: &[ScenarioSpec], read: &[Arc<SourceFile>]) -> bool {
        let imports = imports_digest(read);
        if imports != self.imports {
            // Made with other imports: start afresh.
            self.entries.clear();
            self.imports = imports;
        }
        let mut added = false;
        for sc in plan {
            let Ok(a) = model.drives(&sc.supervisor) else {
                continue;
            };
            if a.kind != crate::syntax::ast::AutomatonKind::Supervisor {
                continue;
            }
            let team = match &sc.formation {
                None => None,
                Some(f) => {
                    let Some(spec) = model.formation(f) else {
                        continue;
                    };
                    let modular = model.modular.get(&a.name) == Some(f);
                    let Some(policy) = spec.known_policy(&a.name, modular) else {
                        continue;
                    };
                    Some((f, modular, policy))
                }
            };
            let had_team = self.team_of(&a.name).is_some();
            if self.entries.contains_key(&a.name) && (had_team || team.is_none()) {
                continue;
            }
            let mut body = Vec::new();
            let put_str = |body: &mut Vec<u8>, x: &str| {
                body.extend_from_slice(&(x.len() as u32).to_le_bytes());
                body.extend_from_slice(x.as_bytes());
            };
            match &team {
                None => body.push(0),
                Some((f, modular, _)) => {
                    body.push(1);
                    put_str(&mut body, f);
                    body.push(u8::from(*modular));
                }
            }
            put_str(&mut body, &a.origin);
            codec::encode_into(&a.automaton, &mut body);
            if let Some((_, _, policy)) = &team {
                policy.encode_into(&mut body);
            }
            self.entries.insert(a.name.clone(), body);
            added = true;
        }
        added
    }
}

/// The model a `simulate` flies its runs on, and the runs.
pub(crate) struct Planned {
    pub model: Model,
    pub plan: Vec<ScenarioSpec>,
    pub cache: CacheUse,
    key: String,
    /// The files the full elaboration's imports read (none after a hit).
    read: Vec<Arc<SourceFile>>,
}

/// The model and runs of `request`: from `cache`'s kit when it has one for
/// this input that covers the runs, else by a full elaboration (then
/// [`store_after`] stores the kit once the runs have computed the rules).
pub(crate) fn model_and_plan(
    file: &Arc<SourceFile>,
    request: &super::SimulateRequest,
    cache: &dyn RunCache,
) -> Result<Planned, Vec<Diagnostic>> {
    let enabled = !cache.tool().is_empty();
    let key = key(cache.tool(), file, request.budget.max_states);
    if enabled
        && let Some(kit) = cache.load(&key).and_then(|b| Kit::decode(&b).ok())
        && let Some(model) = kit.model(file, &request.budget, &request.loader)
        && let Ok(plan) = super::simulate::plan(&model, request)
        && kit.covers(&plan)
    {
        return Ok(Planned {
            model,
            plan,
            cache: CacheUse::Hit,
            key,
            read: Vec::new(),
        });
    }
    let log = Arc::new(Mutex::new(Vec::new()));
    let loader = request.loader.logged(log.clone());
    let model = super::elaborate_with(file, &request.budget, &loader)?;
    let plan = super::simulate::plan(&model, request).map_err(|d| vec![d])?;
    let read = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
    Ok(Planned {
        model,
        plan,
        cache: if enabled {
            CacheUse::Miss { stored: false }
        } else {
            CacheUse::Off
        },
        key,
        read,
    })
}

/// After the runs of a full elaboration: stores its kit, grown by what the
/// runs used (the entry already there, if any, keeps its supervisors), and
/// records in `planned.cache` whether it did.
pub(crate) fn store_after(planned: &mut Planned, cache: &dyn RunCache) {
    if planned.cache != (CacheUse::Miss { stored: false }) {
        return;
    }
    let mut kit = cache
        .load(&planned.key)
        .and_then(|b| Kit::decode(&b).ok())
        .unwrap_or_default();
    if kit.add(&planned.model, &planned.plan, &planned.read) {
        cache.store(&planned.key, &kit.encode());
        planned.cache = CacheUse::Miss { stored: true };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damaged_kit_is_refused() {
        let mut kit = Kit::default();
        kit.entries.insert("S".into(), vec![1, 2, 3]);
        let bytes = kit.encode();
        assert!(Kit::decode(&bytes).is_ok());
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 1;
            assert!(Kit::decode(&b).is_err(), "byte {i} flipped");
        }
        for n in 0..bytes.len() {
            assert!(Kit::decode(&bytes[..n]).is_err());
        }
    }

    #[test]
    fn the_key_changes_with_every_input() {
        let f = SourceFile::new("a.sct", "system a;");
        let k = key("sctc 1", &f, 10);
        assert_ne!(k, key("sctc 2", &f, 10));
        assert_ne!(k, key("sctc 1", &f, 11));
        assert_ne!(k, key("sctc 1", &SourceFile::new("b.sct", "system a;"), 10));
        assert_ne!(k, key("sctc 1", &SourceFile::new("a.sct", "system b;"), 10));
        assert_eq!(k, key("sctc 1", &SourceFile::new("a.sct", "system a;"), 10));
    }
}
