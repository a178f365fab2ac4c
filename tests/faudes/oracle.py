#!/usr/bin/env python3
"""libFAUDES as a reference oracle for sctc's tests.

The Rust tests write automata as .gen files and call this script to have
libFAUDES (the `faudes` Python module, 2.34) read them, compose them,
synthesise supervisors and compare languages. Every command prints one JSON
value on stdout; `batch` runs many commands in one process so that the tests
are not dominated by interpreter start-up.

Commands (paths are .gen files):
  info G                      states, events, transitions, initial, marked (JSON)
  roundtrip IN OUT            read IN with libFAUDES and Write() it to OUT
  supcon PLANT SPEC OUT       SupCon; the result is written to OUT
  parallel A B OUT            Parallel; the result is written to OUT
  controllable PLANT SPEC     IsControllable (true/false)
  trim G OUT                  Trim (accessible and coaccessible part)
  accessible G OUT            Accessible
  deterministic G OUT         Deterministic (subset construction)
  statemin G OUT              StateMin of Deterministic(Accessible(G)), which
                              preserves L and Lm
  nonblocking G               IsNonblocking of Deterministic(G) (true/false)
  langeq A B                  {"generated": bool, "marked": bool}
  time-supcon PLANT SPEC N    median seconds of N runs of SupCon, and the
                              result's states and transitions (JSON)
  time-parallel A B N         the same for Parallel
  time-read G N               median seconds of N runs of System.Read(G)
  time-write G OUT N          median seconds of N runs of Write(OUT) of G
  batch MANIFEST              MANIFEST holds one JSON array of arguments per
                              line; prints one JSON object per line:
                              {"ok": value} or {"error": message}

What libFAUDES requires, and what this script does about it:
  * SupCon and IsControllable demand that plant and specification have the
    same alphabet. A specification over fewer events is lifted first by
    InvProject, which self-loops the missing events at every state; that is
    the usual convention (Wonham) and the one sctc follows. A specification
    with events the plant lacks is an error.
  * The controllable events are the plant's (the System's +C+ flags).
  * SupCon and IsControllable also demand deterministic generators. An
    input with several initial states (or a nondeterministic relation) is
    first replaced by libFAUDES's Deterministic(), which keeps L and Lm; sctc
    determinises the same way.
  * LanguageEquality compares marked languages of deterministic generators.
    For the generated language L(G) we mark every state (MarkAllStates)
    rather than take PrefixClosure: PrefixClosure gives the closure of
    Lm(G), which differs from L(G) when G is blocking. Nondeterministic
    inputs (several initial states) are determinised first, and both
    generators get the union alphabet (events without transitions do not
    change a language).

Exit status: 0 on success, 2 on bad usage or a libFAUDES error, 3 when the
faudes module cannot be imported.
"""

import json
import os
import statistics
import sys
import time


def _import_faudes():
    # The module prints warnings about optional graphics packages on import;
    # they go to stdout, so silence both streams while importing.
    saved_out, saved_err = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        import faudes  # noqa: F401
        faudes.Verbosity(0) if hasattr(faudes, "Verbosity") else None
        return faudes
    finally:
        sys.stdout.flush()
        os.dup2(saved_out, 1)
        os.dup2(saved_err, 2)
        os.close(devnull)
        os.close(saved_out)
        os.close(saved_err)


try:
    faudes = _import_faudes()
except Exception as exc:  # ImportError, or a broken installation
    sys.stderr.write(
        "oracle.py: cannot import the libFAUDES Python module `faudes` "
        f"({exc}); install it with `pip install faudes`\n"
    )
    sys.exit(3)


class OracleError(Exception):
    pass


def read(path):
    g = faudes.System()
    g.Read(path)
    return g


def state_label(g, x):
    name = g.StateName(x)
    return name if name else f"#{x}"


def transitions(g):
    """All transitions as (x1, event name, x2), read with an iterator
    (the Python binding cannot iterate the TransSet itself)."""
    out = []
    it, end = g.TransRelBegin(), g.TransRelEnd()
    while it != end:
        out.append((int(it.X1()), g.EventName(it.Ev()), int(it.X2())))
        it.Inc()
    return out


def info(g):
    events = []
    for e in g.Alphabet():
        name = g.EventName(e) if isinstance(e, int) else str(e)
        events.append(
            {
                "name": name,
                "controllable": bool(g.Controllable(name)),
                "observable": bool(g.Observable(name)),
            }
        )
    states = sorted(int(x) for x in g.States())
    trans = sorted(transitions(g))
    return {
        "name": g.Name(),
        "states": len(states),
        "transitions": len(trans),
        "events": events,
        "state_names": [state_label(g, x) for x in states],
        "transition_list": [
            [state_label(g, a), e, state_label(g, b)] for (a, e, b) in trans
        ],
        "initial": sorted(state_label(g, x) for x in g.InitStates()),
        "marked": sorted(state_label(g, x) for x in g.MarkedStates()),
        "deterministic": bool(faudes.IsDeterministic(g)),
    }


def event_names(g):
    return set(g.EventName(e) if isinstance(e, int) else str(e) for e in g.Alphabet())


def deterministic(g):
    """g itself when deterministic, else libFAUDES's determinisation of it,
    with g's controllable flags."""
    if faudes.IsDeterministic(g):
        return g
    d = faudes.System()
    faudes.Deterministic(g, d)
    for name in event_names(g):
        if g.Controllable(name):
            d.SetControllable(name)
    return d


def lift_spec(plant, spec):
    """The specification over the plant's alphabet (see the module doc)."""
    extra = event_names(spec) - event_names(plant)
    if extra:
        raise OracleError(
            "the specification has events the plant lacks: " + ", ".join(sorted(extra))
        )
    lifted = faudes.System(spec)
    faudes.InvProject(lifted, plant.Alphabet())
    # Copy the plant's controllability, which is the one that counts.
    for name in event_names(plant):
        if plant.Controllable(name):
            lifted.SetControllable(name)
        else:
            lifted.ClrControllable(name)
    return lifted


def supcon(plant, spec):
    res = faudes.System()
    faudes.SupCon(plant, lift_spec(plant, spec), res)
    return res


def parallel(a, b):
    res = faudes.System()
    faudes.Parallel(a, b, res)
    return res


def for_language(g, alphabet, generated):
    h = faudes.System(g)
    if not faudes.IsDeterministic(h):
        d = faudes.System()
        faudes.Deterministic(h, d)
        h = d
    if generated:
        faudes.MarkAllStates(h)
    h.InsEvents(alphabet)
    return h


def langeq(a, b):
    alphabet = faudes.EventSet(a.Alphabet())
    alphabet.InsertSet(b.Alphabet())
    out = {}
    for key, generated in (("generated", True), ("marked", False)):
        ga = for_language(a, alphabet, generated)
        gb = for_language(b, alphabet, generated)
        out[key] = bool(faudes.LanguageEquality(ga, gb))
    return out


def median_time(fn, repeats):
    """Median seconds of `repeats` calls of fn, and the size of the last
    result (so one libFAUDES run both times and checks a large instance)."""
    times = []
    result = None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    out = {"median": statistics.median(times), "repeats": len(times)}
    if result is not None:
        out["states"] = result.Size()
        out["transitions"] = result.TransRelSize()
    return out


def run(args):
    if not args:
        raise OracleError("no command")
    cmd, rest = args[0], args[1:]

    def need(n):
        if len(rest) != n:
            raise OracleError(f"{cmd} takes {n} arguments, got {len(rest)}")

    if cmd == "info":
        need(1)
        return info(read(rest[0]))
    if cmd == "roundtrip":
        need(2)
        read(rest[0]).Write(rest[1])
        return True
    if cmd == "supcon":
        need(3)
        res = supcon(deterministic(read(rest[0])), deterministic(read(rest[1])))
        res.Write(rest[2])
        return {"states": res.Size(), "transitions": res.TransRelSize()}
    if cmd == "parallel":
        need(3)
        res = parallel(read(rest[0]), read(rest[1]))
        res.Write(rest[2])
        return {"states": res.Size(), "transitions": res.TransRelSize()}
    if cmd == "controllable":
        need(2)
        plant = deterministic(read(rest[0]))
        spec = deterministic(read(rest[1]))
        return bool(faudes.IsControllable(plant, lift_spec(plant, spec)))
    if cmd in ("trim", "accessible", "deterministic", "statemin"):
        need(2)
        g = read(rest[0])
        res = faudes.System()
        if cmd == "trim":
            res = faudes.System(g)
            faudes.Trim(res)
        elif cmd == "accessible":
            res = faudes.System(g)
            faudes.Accessible(res)
        elif cmd == "deterministic":
            faudes.Deterministic(g, res)
        else:
            acc = faudes.System(g)
            faudes.Accessible(acc)
            faudes.StateMin(deterministic(acc), res)
        res.Write(rest[1])
        return {"states": res.Size(), "transitions": res.TransRelSize()}
    if cmd == "nonblocking":
        need(1)
        # The language property: on a nondeterministic generator the
        # state-based test is stricter, so determinise first (as sctc does).
        return bool(faudes.IsNonblocking(deterministic(read(rest[0]))))
    if cmd == "langeq":
        need(2)
        return langeq(read(rest[0]), read(rest[1]))
    if cmd == "time-supcon":
        need(3)
        plant = deterministic(read(rest[0]))
        lifted = lift_spec(plant, deterministic(read(rest[1])))

        def timed_supcon():
            sup = faudes.System()
            faudes.SupCon(plant, lifted, sup)
            return sup

        return median_time(timed_supcon, int(rest[2]))
    if cmd == "time-parallel":
        need(3)
        a, b = read(rest[0]), read(rest[1])
        return median_time(lambda: parallel(a, b), int(rest[2]))
    if cmd == "time-read":
        need(2)
        return median_time(lambda: read(rest[0]), int(rest[1]))
    if cmd == "time-write":
        need(3)
        g = read(rest[0])
        return median_time(lambda: g.Write(rest[1]), int(rest[2]))
    raise OracleError(f"unknown command {cmd!r}")


def main(argv):
    if len(argv) >= 1 and argv[0] == "batch":
        if len(argv) != 2:
            raise OracleError("batch takes one manifest file")
        with open(argv[1]) as manifest:
            for line in manifest:
                line = line.strip()
                if not line:
                    continue
                try:
                    out = {"ok": run(json.loads(line))}
                except Exception as exc:  # report per line, keep going
                    out = {"error": str(exc)}
                print(json.dumps(out), flush=False)
        return 0
    print(json.dumps(run(argv)))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as exc:
        sys.stderr.write(f"oracle.py: {exc}\n")
        sys.exit(2)
