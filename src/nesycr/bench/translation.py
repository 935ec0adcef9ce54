"""Table 10: how well a reasoner reads a scene's symbolic state from its camera views alone.

A scene is the settled initial scene of one side of a benchmark episode, built as an episode
builds it, and the simulator observer's state is the reference. The reasoner is asked with no
reference state, so a VLM answers from the views (plain and name-tagged) and the object list
only. Atoms are counted per predicate, a family (every OnTopOf atom, every GripperOpen), and
over all atoms, pooled over the scenes (micro averages), as scene-graph evaluations count them.
A scene whose answer never read as a state counts as an empty answer (every observed atom
missed); a server that fails (a bad key, a wrong model, a refused image) ends the run instead,
and no line is written for the scene, so `--resume` asks it again.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ConfigDict

from nesycr.bench.results import append_line, cut_torn_line, read_lines
from nesycr.bench.stages import images
from nesycr.env.config import ConfigFile, ScenarioSide, Side
from nesycr.env.scenario import open_scenario
from nesycr.errors import UNRECOVERABLE, BenchError, EndpointError, ReasonerError
from nesycr.reasoning.protocol import ObservationRequest, Reasoner
from nesycr.symbolic.atoms import State
from nesycr.symbolic.predicates import DEFAULT_PREDICATES

TRANSLATIONS_FILE = "translations.jsonl"
OVERALL = "all atoms"
PURPOSE = "the symbolic state of the scene shown"
"""Names no target, so a VLM gets the plain state-translation prompt, not the counterfactual one."""


@dataclass(frozen=True)
class Counts:
    """Atoms of one family: in both states, in the answer only, in the observer's only."""

    hits: int = 0
    extra: int = 0
    missed: int = 0

    def __add__(self, other: Counts) -> Counts:
        return Counts(self.hits + other.hits, self.extra + other.extra, self.missed + other.missed)

    @property
    def precision(self) -> float | None:
        said = self.hits + self.extra
        return self.hits / said if said else None

    @property
    def recall(self) -> float | None:
        held = self.hits + self.missed
        return self.hits / held if held else None

    @property
    def f1(self) -> float | None:
        """2PR/(P+R), written so that an answer with no atom of a family that holds scores 0, not n/a."""
        wrong = self.extra + self.missed
        return 2 * self.hits / (2 * self.hits + wrong) if self.hits or wrong else None


def family(atom: str) -> str:
    """The predicate of an atom written as '(Name arg ...)'."""
    return atom.strip().lstrip("(").split()[0].rstrip(")")


def score(predicted: Iterable[str], observed: Iterable[str]) -> dict[str, Counts]:
    """Counts per predicate family, and over all atoms under `OVERALL`."""
    said, held = set(predicted), set(observed)
    counts: dict[str, Counts] = {}
    for atom in said | held:
        one = Counts(hits=int(atom in said and atom in held), extra=int(atom not in held), missed=int(atom not in said))
        counts[family(atom)] = counts.get(family(atom), Counts()) + one
        counts[OVERALL] = counts.get(OVERALL, Counts()) + one
    return counts


class SceneTranslation(BaseModel):
    """One scene's line in translations.jsonl."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    config: str
    episode_id: int
    seed: int
    side: str
    model: str
    observed: list[str]
    predicted: list[str]
    error: str = ""
    input_tokens: int = 0
    output_tokens: int = 0

    @property
    def key(self) -> str:
        return scene_key(self.config, self.episode_id, self.seed, self.side)

    def counts(self) -> dict[str, Counts]:
        return score(self.predicted, self.observed)


def scene_key(config: str, episode_id: int, seed: int, side: str) -> str:
    return f"{config}/{episode_id}/{seed}/{side}"


@dataclass(frozen=True)
class Scene:
    config: str
    side: ScenarioSide

    @property
    def key(self) -> str:
        return scene_key(self.config, self.side.episode_id, self.side.seed, self.side.side.value)


def plan_scenes(
    files: Sequence[ConfigFile], seeds: Sequence[int], sides: Sequence[Side], episodes: Sequence[int] | None = None
) -> list[Scene]:
    """Every chosen side of every chosen episode under every seed, in file and episode order, once each."""
    seeds, sides = tuple(dict.fromkeys(seeds)), tuple(dict.fromkeys(sides))
    return [
        Scene(file.name, file.scenario(episode.episode_id, side, seed))
        for file in files
        for episode in file.episodes
        if episodes is None or episode.episode_id in episodes
        for seed in seeds
        for side in sides
    ]


def translate_scene(scene: Scene, reasoner: Reasoner, model: str) -> SceneTranslation:
    """Build and settle the scene, read the observer's state, and ask the reasoner from the views alone."""
    live = open_scenario(scene.side)
    observed = live.observe()
    request = ObservationRequest(
        purpose=PURPOSE,
        instruction=live.scene.instruction,
        objects=live.world.object_names,
        predicates=DEFAULT_PREDICATES,
        images=images(live.render(), "scene"),
    )
    spent = reasoner.usage().get("translate_observation")
    error, predicted = "", State()
    try:
        predicted = reasoner.translate_observation(request)
    except (*UNRECOVERABLE, EndpointError):
        raise
    except ReasonerError as exc:
        error = f"{type(exc).__name__}: {exc}"
    now = reasoner.usage().get("translate_observation")
    tokens = (0, 0)
    if now is not None:
        tokens = (
            now.input_tokens - (spent.input_tokens if spent else 0),
            now.output_tokens - (spent.output_tokens if spent else 0),
        )
    return SceneTranslation(
        config=scene.config,
        episode_id=scene.side.episode_id,
        seed=scene.side.seed,
        side=scene.side.side.value,
        model=model,
        observed=sorted(str(atom) for atom in observed),
        predicted=sorted(str(atom) for atom in predicted),
        error=error,
        input_tokens=tokens[0],
        output_tokens=tokens[1],
    )


def run_translations(
    scenes: Sequence[Scene],
    reasoner: Reasoner,
    model: str,
    folder: Path,
    *,
    resume: bool = False,
    progress: Callable[[SceneTranslation], None] = lambda _: None,
) -> list[SceneTranslation]:
    """Translate every scene not yet in `folder`/translations.jsonl, one line each as it finishes."""
    path = folder / TRANSLATIONS_FILE
    if path.exists() and not resume:
        raise BenchError(f"{path} exists; pass --resume to continue it, or choose another --out")
    folder.mkdir(parents=True, exist_ok=True)
    done, end = read_lines(path, SceneTranslation, "a scene translation")
    cut_torn_line(path, end)
    if any(line.model != model for line in done):
        raise BenchError(f"{path} holds another model's translations; give this model its own folder")
    keys = {line.key for line in done}
    for scene in scenes:
        if scene.key in keys:
            continue
        line = translate_scene(scene, reasoner, model)
        append_line(path, (line.model_dump_json() + "\n").encode())
        keys.add(line.key)
        done.append(line)
        progress(line)
    return done


def pooled(lines: Iterable[SceneTranslation]) -> dict[str, Counts]:
    total: dict[str, Counts] = {}
    for line in lines:
        for name, counts in line.counts().items():
            total[name] = total.get(name, Counts()) + counts
    return total


def _number(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def translation_table(runs: Sequence[tuple[str, Sequence[SceneTranslation]]]) -> str:
    """Table 10 in Markdown: one row per model overall, then each model's scores per predicate family."""
    lines = [
        "| Model | Scenes | Failed | Precision | Recall | F1 |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for model, scenes in runs:
        c = pooled(scenes).get(OVERALL, Counts())
        failed = sum(1 for s in scenes if s.error)
        lines.append(
            f"| {model} | {len(scenes)} | {failed} | {_number(c.precision)} | {_number(c.recall)} | {_number(c.f1)} |"
        )
    for model, scenes in runs:
        families = pooled(scenes)
        lines += [
            "",
            f"{model}, per predicate family (atoms in both / in the answer only / observed only):",
            "",
            "| Predicate | Both | Answer only | Observed only | Precision | Recall | F1 |",
            "|---|---:|---:|---:|---:|---:|---:|",
        ]
        for name in sorted(families, key=lambda n: (n == OVERALL, n)):
            c = families[name]
            lines.append(
                f"| {name} | {c.hits} | {c.extra} | {c.missed} | {_number(c.precision)} | "
                f"{_number(c.recall)} | {_number(c.f1)} |"
            )
    return "\n".join(lines) + "\n"
