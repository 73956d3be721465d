"""The hand-written development set: tasks worded as people write them, with their goals.

Sources (ours, hand-written, not from fleet_lab/datagen): `human/sites.yaml` (sites and teams in
a compact form) and the task files (`site | goals | task` per line; an impractical line's goals
are its signal, or its signal and the goals meant, `LoA: obj_x@ws_y`, which the build checks
give that signal): `human/tasks.txt`, and
`human/tasks_b.txt`, a second batch written by another hand in other styles before the inference
was changed against it (built into `dev_b.jsonl` / `heldout_b.jsonl`, ids `humanb-...`), and
`human/tasks_c.txt`, a third batch written before the learned candidate ranker, ALL of it held
out (`heldout_c.jsonl`, ids `humanc-...`; no dev part), and `human/tasks_d.txt`, a fourth batch
that is ALL development (`dev_d.jsonl`, ids `humand-...`; no held-out part), and
`human/tasks_e.txt`, a fifth batch written by a writer who had seen neither the parser nor the
earlier batches (`dev_e.jsonl` / `heldout_e.jsonl`, ids `humane-...`); `human/tasks_f.txt` and
`human/tasks_g.txt`, written the same way by two more such writers after the inference changes
that dev_e drove: tasks_f ALL held out (`heldout_f.jsonl`), tasks_g ALL development (`dev_g.jsonl`);
`human/tasks_h.txt` (ALL development, `dev_h.jsonl`) and `human/tasks_i.txt` (ALL held out,
`heldout_i.jsonl`), two more such writers after the inference changes that dev_g drove, and
`human/tasks_j.txt` and `human/tasks_k.txt` (ALL development, `dev_j.jsonl`, `dev_k.jsonl`),
two more after those that dev_h drove; `human/tasks_l.txt` (ALL held out, `heldout_l.jsonl`),
written after every change of that session and evaluated once; `human/tasks_m.txt` (ALL
development, `dev_m.jsonl`) and `human/tasks_n.txt` (ALL held out, `heldout_n.jsonl`), two more
such writers at the start of the next session, before its changes; `human/tasks_o.txt` (ALL
development, `dev_o.jsonl`), harder styles, written after that session's first changes, and
`human/tasks_p.txt` (ALL held out, `heldout_p.jsonl`), the same styles by another writer,
evaluated once at the session's end; `human/tasks_q.txt` (ALL development, `dev_q.jsonl`) and
`human/tasks_r.txt` (ALL held out, `heldout_r.jsonl`), half everyday and half harder styles, two
more such writers at the start of the session after that, before its changes were committed;
`human/tasks_s.txt` (ALL development, `dev_s.jsonl`) and `human/tasks_t.txt` (ALL held out,
`heldout_t.jsonl`), the same mix, two more writers after that session's first changes;
`human/tasks_u.txt` (ALL development, `dev_u.jsonl`), the same mix, after its second round;
`human/tasks_v.txt` (ALL development, `dev_v.jsonl`) and `human/tasks_w.txt` (ALL held out,
`heldout_w.jsonl`), the same mix, two more writers at the start of the next session, and
`human/tasks_x.txt` (ALL development, `dev_x.jsonl`) and `human/tasks_y.txt` (ALL held out,
`heldout_y.jsonl`), two more after its first round of changes, and `human/tasks_z.txt` (ALL
development, `dev_z.jsonl`) after its second; `human/tasks_aa.txt` (ALL development, `dev_aa.jsonl`)
and `human/tasks_ab.txt` (ALL held out, `heldout_ab.jsonl`), two more writers at the start of
the session after that, and `human/tasks_ac.txt` (ALL development, `dev_ac.jsonl`) and
`human/tasks_ad.txt` (ALL held out, `heldout_ad.jsonl`) after its first changes, and
`human/tasks_ae.txt` (ALL development, `dev_ae.jsonl`) after its second and
`human/tasks_af.txt` (ALL development, `dev_af.jsonl`) after its third; `human/tasks_ag.txt`
(ALL development, `dev_ag.jsonl`) and `human/tasks_ah.txt` (ALL held out, `heldout_ah.jsonl`),
two more writers at the start of the session after that, and `human/tasks_ai.txt` (ALL
development, `dev_ai.jsonl`) and `human/tasks_aj.txt` (ALL held out, `heldout_aj.jsonl`) after
its first changes, and `human/tasks_ak.txt` (ALL development, `dev_ak.jsonl`) and
`human/tasks_al.txt` (ALL held out, `heldout_al.jsonl`) after its second, and
`human/tasks_am.txt` (ALL development, `dev_am.jsonl`) and `human/tasks_an.txt` (ALL held out,
`heldout_an.jsonl`) after its third, and `human/tasks_ao.txt` (ALL development, `dev_ao.jsonl`)
and `human/tasks_ap.txt` (ALL held out, `heldout_ap.jsonl`) after its fourth; `human/tasks_aq.txt`,
`human/tasks_as.txt` and `human/tasks_au.txt` (ALL development, `dev_aq.jsonl`, `dev_as.jsonl`,
`dev_au.jsonl`) and `human/tasks_ar.txt`, `human/tasks_at.txt` and `human/tasks_av.txt` (ALL held
out, `heldout_ar.jsonl`, `heldout_at.jsonl`, `heldout_av.jsonl`), six more writers at the start of
the session after that, in three pairs of slants (phone typing and slang, situations that leave
the request implicit, formal tickets), before its changes, and `human/tasks_aw.txt`, `human/tasks_ay.txt`
(ALL development) and `human/tasks_ax.txt`, `human/tasks_az.txt` (ALL held out), four more after its
first changes (visitors describing things, transcribed speech); `human/tasks_ba.txt`, `human/tasks_bc.txt`
(ALL development) and `human/tasks_bb.txt`, `human/tasks_bd.txt` (ALL held out), four more writers at
the start of the session after that, before its changes (non-native and translated wording; long
messages with asides, corrections and lists), and `human/tasks_be.txt`, `human/tasks_bg.txt` (ALL
development) and `human/tasks_bf.txt` (ALL held out), three more after its first changes;
`human/tasks_bh.txt`, `human/tasks_bj.txt` (ALL development) and `human/tasks_bi.txt`,
`human/tasks_bk.txt` (ALL held out), four more at the start of the next session, before its changes
(dictated requests; requests made for or about other people at work).
`build()` expands them into MultiPlan+ records: the reference plan is the symbolic planner's
plan for the annotated goals (structured, no grounding), or the annotated impractical signal,
checked against the feasibility rules; each record keeps its goals in an extra `Goals` field, which fleet eval
uses for goal-condition success. Every fourth task is held out (`heldout.jsonl`); the rest is
`dev.jsonl` (per batch; batches in HELD_OUT_ONLY are held out whole).

    python -m fleet_lab.data.humanset   # rewrites fleet_lab/data/human/{dev,heldout}{,_b}.jsonl
                                        # and heldout_c.jsonl
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop
from fleet_planner.symbolic.backend import SymbolicBackend
from fleet_planner.symbolic.feasibility import Feasibility, assess
from fleet_planner.symbolic.goals import from_specs
from fleet_planner.world import WorldState
from protocol.errors import FleetError
from protocol.messages import GoalSpec
from protocol.site import RobotCard, Site, kind_from_name

from ..multiplan import record_to_dict

HERE = Path(__file__).parent / "human"
SIGNALS = {"LoO": "LoOError", "LoS": "LoSError", "LoL": "LoLError", "LoA": "LoAError"}
HELD_OUT_EVERY = 4  # task k (0-based) with k % 4 == 3 is held out
BATCHES = {"": ("tasks.txt", "human"), "_b": ("tasks_b.txt", "humanb"),
           "_c": ("tasks_c.txt", "humanc"), "_d": ("tasks_d.txt", "humand"),
           "_e": ("tasks_e.txt", "humane"), "_f": ("tasks_f.txt", "humanf"),
           "_g": ("tasks_g.txt", "humang"), "_h": ("tasks_h.txt", "humanh"),
           "_i": ("tasks_i.txt", "humani"), "_j": ("tasks_j.txt", "humanj"),
           "_k": ("tasks_k.txt", "humank"), "_l": ("tasks_l.txt", "humanl"),
           "_m": ("tasks_m.txt", "humanm"), "_n": ("tasks_n.txt", "humann"),
           "_o": ("tasks_o.txt", "humano"), "_p": ("tasks_p.txt", "humanp"),
           "_q": ("tasks_q.txt", "humanq"), "_r": ("tasks_r.txt", "humanr"),
           "_s": ("tasks_s.txt", "humans"), "_t": ("tasks_t.txt", "humant"),
           "_u": ("tasks_u.txt", "humanu"), "_v": ("tasks_v.txt", "humanv"),
           "_w": ("tasks_w.txt", "humanw"), "_x": ("tasks_x.txt", "humanx"),
           "_y": ("tasks_y.txt", "humany"), "_z": ("tasks_z.txt", "humanz"),
           "_aa": ("tasks_aa.txt", "humanaa"), "_ab": ("tasks_ab.txt", "humanab"),
           "_ac": ("tasks_ac.txt", "humanac"), "_ad": ("tasks_ad.txt", "humanad"),
           "_ae": ("tasks_ae.txt", "humanae"),
           "_af": ("tasks_af.txt", "humanaf"), "_ag": ("tasks_ag.txt", "humanag"),
           "_ah": ("tasks_ah.txt", "humanah"), "_ai": ("tasks_ai.txt", "humanai"),
           "_aj": ("tasks_aj.txt", "humanaj"), "_ak": ("tasks_ak.txt", "humanak"),
           "_al": ("tasks_al.txt", "humanal"), "_am": ("tasks_am.txt", "humanam"),
           "_an": ("tasks_an.txt", "humanan"), "_ao": ("tasks_ao.txt", "humanao"),
           "_ap": ("tasks_ap.txt", "humanap"), "_aq": ("tasks_aq.txt", "humanaq"),
           "_ar": ("tasks_ar.txt", "humanar"), "_as": ("tasks_as.txt", "humanas"),
           "_at": ("tasks_at.txt", "humanat"), "_au": ("tasks_au.txt", "humanau"),
           "_av": ("tasks_av.txt", "humanav"), "_aw": ("tasks_aw.txt", "humanaw"),
           "_ax": ("tasks_ax.txt", "humanax"), "_ay": ("tasks_ay.txt", "humanay"),
           "_az": ("tasks_az.txt", "humanaz"), "_ba": ("tasks_ba.txt", "humanba"),
           "_bb": ("tasks_bb.txt", "humanbb"), "_bc": ("tasks_bc.txt", "humanbc"),
           "_bd": ("tasks_bd.txt", "humanbd"), "_be": ("tasks_be.txt", "humanbe"),
           "_bf": ("tasks_bf.txt", "humanbf"), "_bg": ("tasks_bg.txt", "humanbg"),
           "_bh": ("tasks_bh.txt", "humanbh"), "_bi": ("tasks_bi.txt", "humanbi"),
           "_bj": ("tasks_bj.txt", "humanbj"), "_bk": ("tasks_bk.txt", "humanbk")}  # file, id prefix
# batches held out whole: no dev part, nothing tuned on them
HELD_OUT_ONLY = {"_c", "_f", "_i", "_l", "_n", "_p", "_r", "_t", "_w", "_y", "_ab", "_ad", "_ah",
                 "_aj", "_al", "_an", "_ap", "_ar", "_at", "_av", "_ax", "_az", "_bb", "_bd", "_bf",
                 "_bi", "_bk"}
# development whole (written to find failure classes)
DEV_ONLY = {"_d", "_g", "_h", "_j", "_k", "_m", "_o", "_q", "_s", "_u", "_v", "_x", "_z", "_aa", "_ac", "_ae",
            "_af", "_ag", "_ai", "_ak", "_am", "_ao", "_aq", "_as", "_au", "_aw", "_ay", "_ba", "_bc", "_be",
            "_bg", "_bh", "_bj"}


class HumanSetError(FleetError):
    """A site or task line of the hand-written set that does not hold together."""


@dataclass(slots=True)
class Task:
    line: int
    site: str
    goals: list[str]  # GoalSpec texts, or one impractical signal name (LoOError...)
    text: str
    source: str = "tasks.txt"
    meant: list[str] = field(default_factory=list)  # an impractical line's goals: "LoA: obj@ws"


def _signature(skill: str) -> str:
    return {"moveto": "moveto(name, position#x)", "place": "place(position#x)"}.get(
        skill, f"{skill}(name)")


def site_from(name: str, raw: dict[str, Any]) -> tuple[Site, list[RobotCard]]:
    workspaces = [{"name": ws, "positions": [f"position#{k}" for k in ks]}
                  for ws, ks in raw["workspaces"].items()]
    objects = [{"name": o, "position": f"position#{spec.split()[0]}", "weight": int(spec.split()[1])}
               for o, spec in raw["objects"].items()]
    users = [{"name": u, "position": f"position#{p}"} for u, p in raw.get("users", {}).items()]
    site = Site.model_validate({"name": name, "workspaces": workspaces, "objects": objects,
                                "users": users})
    robots = []
    for robot, spec in raw["robots"].items():
        pos, workload, *skills = spec.split()
        robots.append(RobotCard(name=robot, kind=kind_from_name(robot), workload=int(workload),
                                skills=[_signature(s) for s in skills], position=f"position#{pos}",
                                software_version="multiplan", driver="kinematic"))
    return site, robots


def read_tasks(path: Path = HERE / "tasks.txt") -> list[Task]:
    out = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parts = [p.strip() for p in line.split("|", 2)]
        if len(parts) != 3:
            raise HumanSetError(f"{path.name} line {number}: write 'site | goals | task'")
        site, goals, text = parts
        signal, colon, meant = goals.partition(":")
        if colon and signal.strip() in SIGNALS:  # "LoA: obj_x@ws_y": the signal and what was meant
            out.append(Task(number, site, [SIGNALS[signal.strip()]], text, path.name,
                            [g.strip() for g in meant.split(";") if g.strip()]))
            continue
        names = [SIGNALS[goals]] if goals in SIGNALS else [g.strip() for g in goals.split(";")]
        out.append(Task(number, site, names, text, path.name))
    return out


def _verdict(state: WorldState, goals: list[str]) -> Feasibility:
    """What the feasibility rules say of these goal texts, for the requester user#1."""
    return assess(state, from_specs([GoalSpec.parse(g) for g in goals], state, "user#1"))


def reference_plan(site: Site, robots: list[RobotCard], task: Task) -> list[str]:
    """The annotated goals' plan (symbolic planner, structured goals) or the signal, checked."""
    state = WorldState.build(site, robots)
    if task.goals[0].endswith("Error"):
        if task.meant:  # the annotated signal must be the one the rules give for those goals
            said = _verdict(state, task.meant)
            if said.signal != task.goals[0]:
                raise HumanSetError(f"{task.source} line {task.line}: {task.goals[0]} annotated, but "
                                    f"{task.meant} give {said.signal or 'a practical task'}"
                                    + (f" ({said.reason})" if said.reason else ""))
        return [f"{task.goals[0]}()"]
    specs = [GoalSpec.parse(g) for g in task.goals]
    verdict = _verdict(state, task.goals)
    if not verdict.ok:
        raise HumanSetError(f"{task.source} line {task.line}: goals {task.goals} are impractical "
                            f"({verdict.signal}: {verdict.reason})")
    loop = PlanningLoop(SymbolicBackend(), InProcessExecutor(), site, lambda: robots)
    record = loop.run(Mission(task.text, goals=specs, requester="user#1", max_steps=60))
    if record.state.value != "succeeded":
        raise HumanSetError(f"{task.source} line {task.line}: no plan for {task.goals} "
                            f"({record.state.value}: {record.reason})")
    return [s for s in record.plan_text() if s != "endPlanning()"]


def build(out_dir: Path = HERE, suffix: str = "") -> tuple[int, int]:
    """One batch (see BATCHES) into out_dir/dev{suffix}.jsonl and heldout{suffix}.jsonl."""
    tasks_file, prefix = BATCHES[suffix]
    sites = yaml.safe_load((HERE / "sites.yaml").read_text(encoding="utf-8"))
    built = {name: site_from(name, raw) for name, raw in sites.items()}
    dev, held, errors = [], [], []
    for k, task in enumerate(read_tasks(HERE / tasks_file)):
        if task.site not in built:
            raise HumanSetError(f"{task.source} line {task.line}: no site {task.site!r}")
        site, robots = built[task.site]
        try:
            plan = reference_plan(site, robots, task)
        except (HumanSetError, FleetError) as exc:
            errors.append(str(exc))
            continue
        row = record_to_dict(site, robots, plan, task=task.text, scenario=task.site,
                             record_id=f"{prefix}-{k + 1:03d}-{task.site}")
        row["Goals"] = [] if task.goals[0].endswith("Error") else task.goals
        held_out = suffix in HELD_OUT_ONLY or (
            suffix not in DEV_ONLY and k % HELD_OUT_EVERY == HELD_OUT_EVERY - 1)
        (held if held_out else dev).append(json.dumps(row))
    if errors:
        raise HumanSetError("\n".join(errors))
    if dev:
        (out_dir / f"dev{suffix}.jsonl").write_text("\n".join(dev) + "\n", encoding="utf-8")
    if held:
        (out_dir / f"heldout{suffix}.jsonl").write_text("\n".join(held) + "\n", encoding="utf-8")
    return len(dev), len(held)


if __name__ == "__main__":
    import sys

    for batch in sys.argv[1:] or BATCHES:  # e.g. `_d` rebuilds the fourth batch only
        n_dev, n_held = build(suffix=batch)
        print(f"wrote {n_dev} dev and {n_held} held-out records to {HERE} ({BATCHES[batch][0]})")
