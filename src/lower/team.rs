//! The tables of a formation's generated team controller
//! (`V_team_controller.rs`, docs/formation.md): per follower its partition,
//! certified vertex velocities and plant; per module (S_k of one follower,
//! S_kl of a pair) its transitions over team-wide event numbers; and the
//! move rule's table ([`TeamPolicy`]), which `Team::decide` looks up.
//!
//! Event numbering: follower k's events are its plant's own event ids
//! (labels, then O\[i,j\], then P\[i,j\], ring-major) shifted by
//! `event_base[k]`. A module's events are the plant events of its members,
//! found by the composition's own rule (the same name), so each module
//! transition is numbered as its follower's plant numbers it.

use super::controller::{VertexTable, label_index};
use super::{CodegenError, Csr};
use crate::formation::closed_loop::event_roles;
use crate::formation::{FormationModel, Modules, Moves, TeamPolicy};
use crate::hybrid::CertificateTable;

/// One follower's part of the team controller.
#[derive(Clone, Debug, PartialEq)]
pub struct FollowerTables {
    pub name: String,
    /// Its Rust module's name (`follower_a`).
    pub module: String,
    /// Its desired position in the leader's frame (m).
    pub offset: [f64; 2],
    pub radii: Vec<f64>,
    pub angles: Vec<f64>,
    pub vertices: VertexTable,
    /// The team-wide number of its event 0.
    pub event_base: usize,
    /// Its plant's transitions over its own event numbers.
    pub plant: Csr,
    pub plant_initial: usize,
    pub plant_marked: Vec<bool>,
    /// Its own module S_k (an index into [`TeamTables::modules`]).
    pub own_module: usize,
}

/// One module of the modular supervisor.
#[derive(Clone, Debug, PartialEq)]
pub struct ModuleTables {
    /// The supervisor's name (`S_A`, `S_AB`).
    pub name: String,
    /// The followers it watches.
    pub members: Vec<usize>,
    pub states: usize,
    pub initial: usize,
    /// Its transitions over team-wide event numbers.
    pub transitions: Csr,
}

/// Everything the team controller holds besides its fixed runtime.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamTables {
    pub formation: String,
    pub one_at_a_time: bool,
    pub followers: Vec<FollowerTables>,
    pub modules: Vec<ModuleTables>,
    /// `event_base` of every follower and, last, the number of team events.
    pub event_bases: Vec<usize>,
    /// The move rule's table ([`TeamPolicy::entries`]): the radix of its
    /// keys, the keys, and each move as `follower * 8 + label index`.
    pub policy_radix: Vec<u64>,
    pub policy_keys: Vec<u64>,
    pub policy_moves: Vec<usize>,
    /// Whether every key fits in 32 bits.
    pub keys_fit_u32: bool,
    pub policy_longest: u32,
}

/// Rust module names of the followers (lower case, unique).
fn module_names(names: &[&str]) -> Vec<String> {
    let lower: Vec<String> = names.iter().map(|n| n.to_lowercase()).collect();
    let unique = lower
        .iter()
        .enumerate()
        .all(|(k, a)| lower[..k].iter().all(|b| b != a));
    lower
        .iter()
        .enumerate()
        .map(|(k, n)| {
            if unique {
                format!("follower_{n}")
            } else {
                format!("follower_{k}_{n}")
            }
        })
        .collect()
}

impl TeamTables {
    /// The tables of `model` flown by `modules` and the rule `policy` (the
    /// modular closed loop's), with one certificate table per follower.
    pub fn of(
        formation: &str,
        model: &FormationModel,
        certs: &[CertificateTable],
        modules: &Modules,
        policy: &TeamPolicy,
    ) -> Result<TeamTables, CodegenError> {
        let fs = &model.formation.followers;
        let names: Vec<&str> = fs.iter().map(|f| f.name.as_str()).collect();
        let rust_names = module_names(&names);
        let mut event_bases = vec![0usize];
        for p in &model.plants {
            event_bases.push(event_bases.last().unwrap() + p.automaton().alphabet().len());
        }
        let mut out_modules = Vec::with_capacity(modules.modules.len());
        for m in &modules.modules {
            let sup = &m.supervisor;
            if sup.initial().is_empty() {
                return Err(CodegenError::EmptySupervisor {
                    supervisor: sup.name.clone(),
                });
            }
            // The broadcast rule relies on each module's alphabet being
            // exactly its members' events, deterministically.
            let expected: usize = m
                .members
                .iter()
                .map(|&k| model.plants[k].automaton().alphabet().len())
                .sum();
            if sup.alphabet().len() != expected || !sup.is_language_deterministic() {
                return Err(CodegenError::Internal(format!(
                    "module {} is not deterministic over exactly its followers' events",
                    sup.name
                )));
            }
            let roles = event_roles(model, sup);
            let mut team_event = Vec::with_capacity(roles.len());
            for (e, role) in roles.iter().enumerate() {
                let (k, meaning) = role.ok_or_else(|| CodegenError::UnknownEvent {
                    event: sup.alphabet().name(e as u32).to_string(),
                })?;
                let local = model.plants[k]
                    .plant
                    .event(meaning)
                    .expect("the role was read from this plant");
                team_event.push(event_bases[k] + local as usize);
            }
            out_modules.push(ModuleTables {
                name: sup.name.clone(),
                members: m.members.clone(),
                states: sup.num_states(),
                initial: sup.initial()[0] as usize,
                transitions: Csr::of((0..sup.num_states() as u32).map(|x| {
                    sup.edges(x)
                        .iter()
                        .map(|e| (team_event[e.event as usize], e.target as usize))
                        .collect()
                })),
            });
        }
        let mut followers = Vec::with_capacity(fs.len());
        for (k, f) in fs.iter().enumerate() {
            let g = model.plants[k].automaton();
            let own_module = modules
                .modules
                .iter()
                .position(|m| m.members == [k])
                .expect("synth::modules builds one module per follower");
            followers.push(FollowerTables {
                name: f.name.clone(),
                module: rust_names[k].clone(),
                offset: f.offset,
                radii: f.design.partition.radii().to_vec(),
                angles: f.design.partition.angles().to_vec(),
                vertices: VertexTable::of(&f.design, &certs[k])?,
                event_base: event_bases[k],
                plant: Csr::of((0..g.num_states() as u32).map(|x| {
                    g.edges(x)
                        .iter()
                        .map(|e| (e.event as usize, e.target as usize))
                        .collect()
                })),
                plant_initial: g.initial()[0] as usize,
                plant_marked: (0..g.num_states() as u32).map(|x| g.is_marked(x)).collect(),
                own_module,
            });
        }
        let entries: Vec<(u64, usize, crate::hybrid::Label)> = policy.entries().collect();
        Ok(TeamTables {
            formation: formation.to_string(),
            one_at_a_time: model.formation.moves == Moves::OneAtATime,
            followers,
            modules: out_modules,
            event_bases,
            policy_radix: policy.radix().to_vec(),
            keys_fit_u32: policy
                .radix()
                .iter()
                .try_fold(1u64, |a, &r| a.checked_mul(r))
                .is_some_and(|s| s <= u64::from(u32::MAX) + 1),
            policy_keys: entries.iter().map(|e| e.0).collect(),
            policy_moves: entries
                .iter()
                .map(|&(_, k, l)| k * 8 + label_index(l))
                .collect(),
            policy_longest: policy.longest,
        })
    }
}
