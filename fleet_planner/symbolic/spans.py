"""Task text to spans: the cut of a clause into spans (runs of content words, each opened by
the preposition before it) with the clause's markers (verb, skill, need, requester, pronoun,
throw-away verb, states), and the tests of whether a word is a verb or a noun where it stands.
The word lists and the matching of words to names are in words.py. Pure functions; goal
inference (infer.py) scores the spans and chooses the goals.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from typing import Any

from . import glosses, wordnet
from . import lexicon as L
from .verbs import dictionary_verb, narrated_past, verb_of, wordnet_base
from .words import (
    ACTION_VERBS,
    AT_PREPS,
    GENERIC,
    NEED_WORDS,
    PARTICLES,
    PERSON_WORDS,
    REQUESTER_SUBJECTS,
    SOURCE_PREPS,
    STOP,
    VERB_LEAD,
)


@dataclass(frozen=True, slots=True)
class Scored:
    name: str
    score: float

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "score": round(self.score, 3)}


@dataclass(slots=True)
class Span:
    prep: str | None
    words: list[str]
    index: int  # position among the clause's spans
    objects: list[Scored] = field(default_factory=list)  # best first
    places: list[Scored] = field(default_factory=list)
    person: bool = False
    category: str | None = None
    plural: bool = False  # "each seat", "all the cups", "both"
    speaker: bool = False  # "I'm at the bench", "I'm outside on the patio": where the requester is
    theme: bool = False  # right after "hand me", "toss her": what is handed over, never a person
    named: bool = False  # a name no dictionary has, said to be somewhere: "Priya's at the dock"

    @property
    def text(self) -> str:
        return " ".join(([self.prep] if self.prep else []) + self.words)

    @property
    def obj_score(self) -> float:
        return self.objects[0].score if self.objects else 0.0

    @property
    def place_score(self) -> float:
        return self.places[0].score if self.places else 0.0


@dataclass(slots=True)
class ClauseView:
    tokens: list[str]
    spans: list[Span]
    verb: str | None = None  # a transport verb stem, a skill, or an action verb
    skill: str | None = None
    need: bool = False
    requester: bool = False
    pronoun: bool = False
    dispose: bool = False
    states: list[str] = field(default_factory=list)
    subject_i: bool = False  # "I", "we": the requester speaks
    subject_first: bool = False  # "I can rinse it": the requester's own action, not a task
    action: str | None = None  # an action verb no lexicon skill names ("water", "heat")
    statement: bool = False  # "there is...", "the crate is padlocked": says, does not ask
    there: bool = False  # "... it there": at the place named before
    home: bool = False  # "... back where it belongs": the place its kind is kept
    where_was: bool = False  # "... file the papers where it was": where the thing before stood
    before: bool = False  # "once it has been unwrapped": happens before the clause it qualifies
    subordinate: bool = False  # opened by once/when/after/before/until
    negated: bool = False  # "don't bring notes 1", "leave the cup where it is": not to be done
    own: bool = False  # "I need to scan them", "I'd like to read it": the speaker's own action


# --- spans -----------------------------------------------------------------------------------
def clause_view(tokens: list[str], skills: set[str], nouns: frozenset[str] = frozenset()) -> ClauseView:
    view = ClauseView(tokens, [])
    copula = False
    last_i = -99  # where "I"/"we" was last said
    words: list[str] = []
    prep: str | None = None
    prev = ""

    quantified = False

    speaking = False  # after "I'm" / "I am" / "we are": the spans say where the speaker is
    obliged = False  # after "has" / "is" before "to": an obligation, the next "to" no preposition
    recipient_at = -99  # where the verb's recipient ("pass me", "give her") was said
    at_recipient = False  # just said "to me"
    theme = False

    def close() -> bool:
        nonlocal quantified, theme
        if words:
            view.spans.append(Span(prep, list(words), len(view.spans), plural=quantified,
                                   speaker=speaking, theme=theme))
            quantified = theme = False
            words.clear()
            return True
        return False

    for i, tok in enumerate(tokens):
        if speaking and tok in (",", "and", "could", "can", "would", "please", "but", "so"):
            if close():
                prep = None
            speaking = False
        elif prev in REQUESTER_SUBJECTS and tok in ("m", "am", "re", "are"):
            if close():
                prep = None
            speaking = True
        prev_verb = bool(view.verb) and prev != "" and L.verb_stem(prev) == view.verb
        nounish = tok in PERSON_WORDS or tok in L.STATE_SKILLS
        verb, skill = (None, None) if nounish else verb_of(tok, skills)
        if tok in ("come", "comes") and tokens[i + 1:i + 2] and tokens[i + 1] in _COMING:
            verb = "go"  # "could it come to the table" (not "her dressing has come loose")
        if verb is None and view.verb == "give" and prev in _LIGHT and tok.isalpha() and \
                tok not in nouns and wordnet.knows(tok, "verb"):
            verb, skill = dictionary_verb(tok, skills)  # "could it be given a good shake"
        lacking = tok == "got" and (tokens[max(0, i - 2):i] in (["has", "not"], ["have", "not"]) or (
            prev in ("is", "has", "have") and tokens[i + 1:i + 2] == ["no"]))  # "she's got no scanner"
        if lacking:
            verb = skill = None  # "the pupil hasn't got handout two": a lack, so a want
            view.need = True
        nouned = skill in ACTION_VERBS and skill not in skills and i and prev not in VERB_LEAD | NEED_WORDS
        if nouned:
            verb = skill = None  # "ugly water spots": a noun here, not the action "water"
        imperative = tok == "read" and not view.need and tokens[i + 1:i + 2] and \
            (tokens[i + 1] in L.DETERMINERS or tokens[i + 1] in nouns) and (not i or prev in VERB_LEAD)
        # "read the novel to me": the action, not a need
        if verb is None and view.verb is None and not view.spans and not words and not nouned and \
                not view.subject_i and (imperative or _unknown_verb(tokens, i, nouns)):
            verb, skill = dictionary_verb(tok, skills)  # "shred the documents", "shelve it"
        elif view.verb is None and words and _robot_asked(tokens, i, words) and tok.isalpha() and \
                tok not in _NOT_VERBS and tok not in nouns:
            words.clear()  # "could housekeeping bot iron the sheet": the robot, then its verb
            verb, skill = found if (found := verb_of(tok, skills))[0] else \
                dictionary_verb(tok, skills)
        elif verb is None and view.verb is None and prev in NEED_WORDS and tok.endswith("ing") and \
                not words and wordnet.knows(tok, "verb") and (
                    tokens[i + 1:i + 2] in ([],) or tokens[i + 1] in _AFTER_GERUND | {"away"}) and (
                    tokens[max(0, i - 2)] in L.PRONOUNS or any(
                        sp.prep is None and _a_thing(sp.words[-1], nouns) for sp in view.spans)):
            # (not "my hands need protecting"; "both cups on the shelf want throwing away")
            # "it wants pruning back": the action asked for, a skill here or one nobody has
            base = wordnet_base(wordnet.default("verb"), tok)
            verb, skill = verb_of(base, skills)
            verb, skill = (verb, skill) if verb is not None else dictionary_verb(base, skills)
            # ("needs washing, so drop it in the sink"; "want throwing away": into the bin)
            verb = verb if skill is not None or verb in L.DISPOSE_VERBS else None
        elif verb is None and view.verb is None and view.need and prev == "be" and \
                tok.endswith("ed") and tok not in _NOTICE and wordnet.knows(tok, "verb"):
            base = wordnet_base(wordnet.default("verb"), tok)  # "the cup should be washed"
            verb, skill = verb_of(base, skills)
            verb, skill = (verb, skill) if verb is not None else dictionary_verb(base, skills)
        polishing = tok.endswith("ing") and skill  # "needs polishing"
        if skill is not None and prev == "to" and view.need and (words or view.spans):
            break  # "needs tape to seal the boxes": what it is for, not another goal
        if verb is not None and (words or view.spans) and _in_relative(tokens, i):
            verb = skill = None  # "a cap that nobody can shift": what the cap is, no request
        if verb is not None and tok.endswith("ing") and prev in ("is", "are", "was", "were", "am"):
            verb = skill = None  # "it's getting cold": how things go, no request
        if verb is not None and tok.endswith("ed") and prev in ("is", "are", "am") and \
                "not" not in tokens[:i]:
            verb = skill = None  # "my gloves are scrubbed in": how things are (not "isn't cleaned")
        if verb is not None and ((prev == "be" and tok in _NOTICE) or (
                prev == "not" and tokens[i - 2:i - 1] in (["can"], ["could"]))):
            verb = skill = None  # "please be advised that", "can't serve it like that": no action
        if verb is not None and L.verb_stem(tok) in ("keep", "kept") and tokens[i + 1:i + 2] and \
                tokens[i + 1].endswith("ing"):
            verb = skill = None  # "I keep sneezing": goes on happening, nothing kept anywhere
        narrated = verb is not None and narrated_past(tok) and (
            (i == 0 and tokens[1:2] in (["my"], ["our"])) or prev == "who" or (
                prev in ("somebody", "someone") and tokens[i - 2:i - 1] != ["if"]))  # "if someone fetched"
        if narrated:
            # "left my keycard in the wardrobe, ...": what the speaker did; "who left the axe
            # lying about?": what somebody did
            verb = skill = None
        if verb is not None and tok in _MINDING:
            verb = skill = None  # "you know the hinge on the bench": what is known, no task
        if verb is not None and not _noun_use(tokens, i, nouns):
            close()
            prep = None
            view.own = view.own or (verb not in L.TRANSPORT_VERBS and _own_infinitive(tokens, i))
            if skill == tok and skill not in ACTION_VERBS and skill not in skills:
                view.verb, view.action = verb, skill
            elif skill in ACTION_VERBS and skill not in skills and view.verb is not None:
                pass  # "need washing - bring them": the transport verb says what to do
            elif skill in ACTION_VERBS and skill not in skills:
                view.verb, view.action = verb, skill
            elif view.verb is None or polishing or skill:
                view.verb, view.skill = verb, skill or view.skill
            if view.action and skill is None and verb in L.TRANSPORT_VERBS:
                view.action = None  # "lock away the laptop... put it in the cupboard"
            view.subject_first = view.subject_first or 0 <= i - last_i <= 3
            if verb in L.DISPOSE_VERBS or (verb in ("take", "throw") and tokens[i + 1:i + 2] == ["out"]):
                view.dispose = True
        elif tok == "out" and (prev in ("run", "is", "are", "been") or (
                prev in ("m", "am", "re") and tokens[i + 1:i + 2] == ["of"])):  # "I'm out of paint"
            view.need = True  # "the printer has run out of paper", "table 2 is out of napkins"
            speaking = False  # "we're out of tape at rack A": where it is short, not who speaks
        elif (tok in L.STATE_SKILLS or tok in ("padlocked", "screwed")) and \
                tokens[i + 1:i + 2] not in (["myself"], ["ourselves"], ["himself"], ["herself"]):
            view.states.append(tok)
        elif tok in PARTICLES and prev_verb and tokens[i + 1:i + 2] and (
                tokens[i + 1] in L.DETERMINERS or tokens[i + 1] in nouns):
            pass  # "take out the trash", "lay out notes 1": a particle of the verb, no preposition
        elif tok == L.CORRECTION:
            close()
            after = tokens[i + 1] if i + 1 < len(tokens) else ","
            if after in (",", ".", "!", "?", ";") or after in L.POLITE | {"thanks", "thank"} or \
                    verb_of(after, skills)[0] is not None:
                said = view.spans[-1] if view.spans else None  # "the key for the bolts, wrench
                same = [sp for sp in view.spans[:-1] if said and (sp.prep is None) == (said.prep is None)]
                if same:  # i mean, give me": the wrench instead of the key (for the bolts)
                    del view.spans[view.spans.index(same[-1]):-1]
                    for k, sp in enumerate(view.spans):
                        sp.index = k
            elif view.spans:  # "on the printer no wait in the cupboard": the cupboard instead
                view.spans.pop()
            prep = None
        elif lacking or narrated:
            close()
            prep = None
        elif tok in ("stays", "stay", "remains", "remain") and words:
            close()  # "the orchid stays": said of it, nothing asked (of it alone)
            prep, copula = None, copula or len(view.spans) == 1
        elif tok in _RESTING | _RESTS and (words or (prev in ("is", "are") and tok != "waiting")) and \
                tokens[i + 1:i + 2] and (
                tokens[i + 1] in L.PREPS or tokens[i + 1:i + 3] == ["next", "to"]):
            close()  # "the spare cartridge sitting by the printer": where it is comes next
            prep = None
            copula = copula or tok in _RESTS  # "the tape sits on the packing table": says
        elif tok in _OBLIGED and tokens[i + 1:i + 2] == ["to"] and (
                words or view.spans or prev in ("it", "that", "this", "one", "they")
                or (tok in ("supposed", "meant") and prev in _OBLIGED)):
            view.need = True  # "the piano has to come off the stage", "each is to be stowed"
            if close():
                prep = None
            obliged = True
        elif tok == "to" and obliged:
            obliged = False  # the infinitive's "to", no destination
        elif tok == "due" and (words or view.spans):
            view.need = True  # "the thermometer is due back in pharmacy"
            if close():
                prep = None
        elif tok == "without" and ("cannot" in tokens[:i] or (
                "not" in tokens[:i] and set(tokens[:i]) & _ABLE) or (
                tokens[i + 1:i + 2] in (["his"], ["her"], ["their"]) and view.spans)):
            close()  # "I can't sow anything without the seeds", "Daniels is in the bay without his helmet"
            view.spans = [replace(sp, index=k) for k, sp in enumerate(
                sp for sp in view.spans if sp.prep != "not")]  # what cannot be done, no exclusion
            prep, view.need = None, True
        elif tok in L.PREPS and prev == "except":
            close()  # "except for the orchid": not that one
        elif tok in L.PREPS:
            close()
            prep = "to" if tok == "with" and prev in ("belong", "belongs", "go", "goes") else tok
            # "bring them to me on stage": where the requester is, not another destination
            speaking = speaking or (at_recipient and prev in ("me", "us") and tok in _WHERE_ONE_IS)
        elif tok in (",", "and", "or", "not", "but", "except") and not (
                tok == "or" and prev in L.DETERMINERS):
            close()
            prep = "not" if tok in ("not", "except") else None
        elif tok in REQUESTER_SUBJECTS or tok in L.REQUESTER_WORDS:
            if close():
                prep = None
            at_recipient = (prev in ("to", "for") or prev_verb) and tok in ("me", "us")
            recipient_at = i if prev_verb and tok in _RECIPIENTS else recipient_at
            view.requester = view.requester or tok in L.REQUESTER_WORDS
            view.subject_i = view.subject_i or tok in REQUESTER_SUBJECTS
            asked = prev in ("could", "can", "may", "might", "shall")  # "could I get the pillow"
            last_i = i if tok in REQUESTER_SUBJECTS and not asked else last_i
        elif (tok in NEED_WORDS and not _thing_has(tokens, i)) or tok == "where":
            if close() or prep in ("to", "over"):
                prep = None  # "possible to have the drive": an infinitive; "over there needs ..."
            view.need = True
        elif (tok in L.PRONOUNS | {"they"} and tok not in ("this", "that", "these", "those", "one") and
              prev not in _PLACE_PREPS and not _ambient(tokens, i)) or (
                tok == "one" and prev in ("that", "this") and i == 1) or (
                tok in ("that", "this") and i == 0 and tokens[1:2] and tokens[1] in _SAID_OF):
            view.pronoun = True  # "those printouts next to it": where, not what; "that one has to go"
            recipient_at = i if prev_verb and tok in _RECIPIENTS else recipient_at
        elif tok in ("both", "all") and i == 0 and tokens[1:2] and tokens[1] in _SAID_OF | {
                "are", "were", "have", "go", "need", "to", "into", "onto"}:
            view.pronoun = True  # "... Both are to be stored in the gear room", "...: both to the easel"
        elif tok in ("these", "those") and (tokens[i + 1:i + 2] in ([],) or (
                tokens[i + 1] not in nouns and not wordnet.knows(tokens[i + 1]))):
            view.pronoun = True  # "both of those should be on stage" (not "those printouts")
        elif tok in ("should", "must") and tokens[i + 1:i + 2] == ["be"] and (
                words or view.spans or prev in L.PRONOUNS):  # "both of those should be on stage"
            view.need = True  # "the paper should be on my desk": a wish, not a narration
            if close():
                prep = None
        elif tok == "there" and i == 1 and prev in ("is", "are"):
            view.need = True  # "is there any water in the minibar?": a request
        elif tok == "no" and (prev in ("there", "has", "have", "got") or tokens[max(0, i - 2):i] in (
                ["there", "is"], ["there", "are"])):
            view.need = True  # "there's no salt at our table", "table two has no napkins": a want
            copula = True
        elif tok == "there" and (view.verb is not None or view.need or i == len(tokens) - 1) and \
                tokens[i + 1:i + 2] not in (["is"], ["are"], ["was"]) and \
                prev not in ("are", "re", "were"):  # "while you're there": meanwhile
            view.there = True  # "unwrap it there": at the place named before
        elif tok in ("it", "them") and (prev in ("beside", "alongside") or tokens[i - 2:i] == [
                "next", "to"]) and view.verb is not None and not _in_relative(tokens, i - 1) and \
                not set(tokens[max(0, i - 3):i - 1]) & (_RESTING | _RESTS):  # "lying next to it": where it is
            view.there = True  # "then put the screwdriver next to it": where that one went
        elif tok == "there" or (tok in ("is", "are", "was", "has") and (
                view.spans or words or prev in ("it", "this", "that", "they"))):
            copula = True  # "there is a ream in the cupboard", "the crate is padlocked"
            if close():
                prep = None  # "table 2 | is out of napkins": the subject ends here
        elif tok == "ready":
            view.need = True  # "the soup for table 2 is ready"
        elif tok == "of":
            if prep is not None and words and words[-1] in _WHERE_IN and len(words) == 1:
                words.clear()  # "in the middle of the stage": on the stage
        elif tok in _COUNTS and not words and tokens[i + 1:i + 2] and tokens[i + 1].isalpha() and \
                tokens[i + 1] not in L.PREPS and tokens[i + 1] not in STOP:
            quantified = True  # "two lots of notes", "bring two cups": a count, not notes 2
        elif tok in L.PLURAL_QUANTIFIERS and tok != "any" and tokens[i + 1:i + 2] != ["over"]:
            quantified = True
        elif tok == "one" and words and prep is None and not set(words) & (nouns | _PICKING) and \
                any(sp.prep is None for sp in view.spans):
            words.clear()  # "brush please, the small one": the brush again, described
        elif tok in STOP and not (tok in nouns and (prev in L.DETERMINERS or (
                words and tokens[i + 1:i + 2] and tokens[i + 1] in _PHRASE_ENDS))):
            # "the can", "the green can with the long spout" are a can ("can you" is no can)
            if close():
                prep = None
        elif words and (words[-1].isdigit() or words[-1] in L.ORDINALS) and prep is not None and \
                tok in nouns and tokens[i + 1:i + 2] != ["of"] and _opens_name(tok, nouns) and \
                any(not (w.isdigit() or w in L.ORDINALS) for w in words):  # ("in the second seat")
            close()  # "notes 1 on seat 1 notes 2 on seat 2": a name after a number starts anew
            prep = None
            words.append(tok)
        elif tok in L.REPORTING and words and tokens[i + 1:i + 2] and tokens[i + 1] in _HEARD_FROM:
            close()  # "the guest at table two says he still has no glass": who speaks ends here
            prep = None
        else:
            theme = theme or (not words and prep is None and 0 < i - recipient_at <= 2)
            words.append(tok)
        prev = tok
    close()
    if view.verb is None and not view.need and {"please", "pls", "plz"} & set(tokens) and \
            any(sp.prep is None and not sp.person for sp in view.spans):
        view.need = True  # "water from the minibar please", "brush please": asked for
    view.requester = view.requester or (view.subject_i and (
        view.need or (view.verb in L.TO_REQUESTER_VERBS and not view.subject_first)))
    view.skill = view.skill or view.action
    for sp in view.spans[1:] if view.verb is None else []:
        if sp.prep is None and len(sp.words) == 1 and sp.words[0] in L.BIN_WORDS:
            sp.prep = "into"  # "the bottle and the bag - rubbish, both of them": into the rubbish
    view.dispose = view.dispose or any(  # "chuck them in the rubbish": where waste goes
        sp.prep in ("in", "into") and sp.words[-1:] and sp.words[-1] in L.BIN_WORDS for sp in view.spans)
    view.home = any(tok in ("belongs", "belong", "lives", "live") and tokens[i - 2:i] in (
        ["where", "it"], ["where", "they"]) for i, tok in enumerate(tokens)) or view.verb in (
        "reshelve", "shelve", "restock")  # "... where it belongs", "reshelve the chemistry book"
    view.where_was = any(tokens[i:i + 3] in (["where", "it", "was"], ["where", "they", "were"])
                         for i in range(len(tokens)))
    view.negated = _negated(tokens)
    first = view.spans[0] if view.spans else None
    if first is not None and first.prep is None and first.words == tokens[:1] and tokens[1:2] == ["is"] \
            and tokens[2:3] and tokens[2] in AT_PREPS | {"on"} and tokens[0].isalpha() and \
            tokens[0] not in nouns and not wordnet.is_word(tokens[0]):
        first.named = True
    if copula and view.verb is None and not view.need:
        view.statement = True
    elif view.subject_first and not view.need and not view.requester:
        view.statement = True  # "I'll grab it on my way out", "so I can rinse it"
    elif view.verb is None and not view.need and (view.subject_i or tokens[:1] == ["why"]):
        view.statement = True  # "I knocked my coffee over on the desk", "why are the plates still there"
    return view


_ROBOT_WORDS = L._w("bot bots robot robots arm arms drone drones dog dogs droid machine")


_COMING = L._w("to into onto over through back down up in here round across")
_NOTICE = L._w("advised informed notified reminded aware noted told")  # "please be advised that"
# what may follow a noun that ends its phrase: "the memory stick that is up at the lectern"
_AFTER_NOUN = L.PREPS | L._w("that which is was ? ! please , . and")
_HEARD_FROM = L._w("he she they we i it there that the")
_WANTING = L._w("need needs needed want wants wanted have has had like got going plan hope mean")
_ASKED = L._w("you u someone somebody anyone anybody robot robots bot")


def _own_infinitive(tokens: list[str], i: int) -> bool:
    """"I need to scan them", "we'd like to rehearse it": what the speaker will do, once the
    thing asked for is there (not "I need you to wipe it"); "I have a pile of handouts to sort"."""
    before = set(tokens[max(0, i - 5):i - 2])
    if i >= 3 and tokens[i - 1] == "to" and any(_thing_has(tokens, k) for k in range(1, i - 2)):
        return True
    return i >= 3 and tokens[i - 1] == "to" and tokens[i - 2] in _WANTING and \
        bool(before & {"i", "we"}) and not before & _ASKED


def _robot_asked(tokens: list[str], i: int, words: list[str]) -> bool:
    """Right after "can the bench arm", "could one of the bots": a robot asked to do something."""
    return tokens[0] in ("can", "could", "would", "will") and (
        words[-1] in _ROBOT_WORDS or words[-1].startswith("ro_")) and tokens[i - 1] == words[-1]


def _in_relative(tokens: list[str], i: int) -> bool:
    """The word follows "that" / "which" / "who" within three words, no comma between."""
    for k in range(i - 1, max(-1, i - 4), -1):
        if tokens[k] in (",", ".", ";", "and", "then"):
            return False
        if tokens[k] in ("that", "which", "who") and k > 0 and tokens[k - 1].isalpha() and \
                tokens[k - 1] not in _NO_RELATIVE_HEAD:
            return True  # not "make sure that you put...", "I think that..."
    # "the red thing you spray on fires", "the board I mix my colours on": a noun after an
    # article, then who does it
    return i >= 2 and tokens[i - 1] in ("you", "we", "they", "i") and (tokens[i - 2] in _ANY_THING or (
        tokens[i - 2] not in _NOT_VERBS and wordnet.knows(tokens[i - 2])
        and any(t in L.DETERMINERS for t in tokens[max(0, i - 4):i - 2])))


_ANY_THING = GENERIC | {"one", "ones"}


def _opens_name(tok: str, nouns: frozenset[str]) -> bool:
    """The first word of a two-word name of this site ("notes" of notes 1, "seat" of seat 2)."""
    return any(n.startswith(tok + " ") for n in nouns)


_AMBIENT = L._w("dark dim cold hot warm chilly freezing boiling stuffy stifling humid noisy loud bright "
                "sunny gloomy")
_DEGREE = L._w("too so very really quite a bit getting far way")


def _ambient(tokens: list[str], i: int) -> bool:
    """"it is too dark to read": the weather's "it", no thing said before."""
    if tokens[i] != "it" or tokens[i + 1:i + 2] not in (["is"], ["s"], ["was"], ["gets"], ["feels"]):
        return False
    k = i + 2
    while k < len(tokens) and tokens[k] in _DEGREE:
        k += 1
    return k < len(tokens) and tokens[k] in _AMBIENT


def _negated(tokens: list[str]) -> bool:
    """"don't / do not / never / dont + verb", "leave X where it is / alone / as it is"."""
    text = " ".join(tokens)
    if re.match(r"^(please |pls |just |but )*(don t|dont|do not|never|no need to) ", text):
        return True
    stay = r"\b(where (it|they) (is|are)|alone|as (it|they) (is|are))\b"
    return bool(re.match(r"^(please |just |but )*leave\b.*" + stay, text))


_PLACE_PREPS = L._w("to beside near by next on onto under behind into in at")
_COUNTS = L._w("two three four five six seven eight nine ten twenty dozen")  # "make ten copies"
_QUANTIFIERS = L.PLURAL_QUANTIFIERS | L._w("no another")
_PHRASE_ENDS = L._w("with in on from at of , . ? ! and")
_OBLIGED = L._w("has have is are was were supposed meant")  # "it was supposed to be at the desk"
_LIGHT = L._w("a good quick proper little")  # "give it a good shake": the noun is the action
_RESTING = L._w("sitting lying standing sat lain stood kept stored resting waiting held located situated "
                   "hanging parked")
_WHERE_IN = L._w("middle centre center back front top bottom end side corner edge rear far")
_RESTS = L._w("sits lies stands rests hangs")
_DESCRIBING_SKILLS = L._w("open clean dry empty")  # also adjectives ("a polish" is the action)
_SAID_OF = NEED_WORDS | _OBLIGED | L._w("goes can should must will belongs")  # "that needs doing"
# what may follow "it wants pruning": no noun ("needs packing tape" asks for tape)
_AFTER_GERUND = L.PREPS | L.FILLER | L._w(", . ! ? ; today now asap again first soon urgently")
# words that pick one of several ("the other one", "the second one"), not describe it
_PICKING = L.OTHER_WORDS | set(L.ORDINALS) | L._w("same last next previous left right top bottom "
                                                  "middle front back first final")
_WHERE_ONE_IS = AT_PREPS | L._w("under behind over")  # "give me under the car": where I am
_RECIPIENTS = L._w("me us him her them")  # "pass me the pruners": the next phrase is handed over
_OBJECT_LEADS = L.DETERMINERS | L.PRONOUNS | L.REQUESTER_WORDS | {"any", "every", "all", "both"}
_NOT_VERBS = (PERSON_WORDS | NEED_WORDS | STOP | L.PREPS | REQUESTER_SUBJECTS | set(L.ORDINALS)
              | L.OTHER_WORDS
              | L._w("hi hey hello ok okay oops ugh yo dear sir madam excuse pardon sorry thanks"))
# pronouns open a statement ("they both have to be out on stage", "everything that's in the
# shed, I want it..."), never an imperative
_PRONOUN_SUBJECTS = L._w("they he she everything everyone everybody something someone somebody "
                         "anything nothing")
# a clause's subject speaks or wants: "Reception says ...", "Dana wants the key"
_SAYS = L._w("says said tells told wants wanted needs needed asks asked reckons thinks mentioned")
# what a "that" of a relative clause never follows: "make sure that", "I think that", "to that"
_NO_RELATIVE_HEAD = (L.PREPS | L.REPORTING | (_NOT_VERBS - L.DETERMINERS)
                     | L._w("sure knew hope mean means guess believe so such see make check ensure "
                            "remember tell"))


def _unknown_verb(tokens: list[str], i: int, nouns: frozenset[str]) -> bool:
    """A clause's first word that no list knows, followed (at most one more unknown word
    between: "shrink wrap the crate") by what opens an object phrase: an imperative verb."""
    tok = tokens[i]
    if not tok.isalpha() or len(tok) < 3 or tok in nouns or tok in _NOT_VERBS or tok in _PRONOUN_SUBJECTS:
        return False
    if i and tokens[i - 1] in L.DETERMINERS | _QUANTIFIERS:
        return False  # "is there any chance you could find it": a noun after a determiner
    if tokens[i + 1:i + 2] and tokens[i + 1] in _SAYS:
        return False  # "Facilities says the toner should ...": who says it, no verb
    if tokens[i + 1:i + 2] in (["sure"], ["certain"]):
        return False  # "pretty sure it is in the cupboard": a hedge
    if tokens[i + 1:i + 2] and (tokens[i + 1].isdigit() or tokens[i + 1] in L.ORDINALS) and \
            wordnet.knows(tok):
        return False  # "handout one is too big": a noun and its number
    for j in (i + 1, i + 2):
        nxt = tokens[j] if j < len(tokens) else ""
        if nxt in _OBJECT_LEADS or nxt.isdigit() or nxt in _COUNTS:
            return True
        if j == i + 1 and nxt in PARTICLES:
            continue  # "warm up the milk", "tidy up the desk"
        if j == i + 1 and nxt in nouns and wordnet.knows(tok, "verb"):
            # "laminate notes 2": a verb before a name (not "red cup": no verb; not "pen drive
            # to seat three": a noun of a name said on its way somewhere)
            return not (wordnet.knows(tok) and tokens[i + 2:i + 3] in (["to"], ["onto"], ["into"]))
        if j == i + 2 or not nxt.isalpha() or nxt in nouns or nxt in _NOT_VERBS or \
                verb_of(nxt, set())[0] is not None:
            return False
    return False


def _a_thing(word: str, nouns: frozenset[str]) -> bool:
    return word in nouns or wordnet.is_thing(wordnet.default(), [word], made=True)


def _thing_has(tokens: list[str], i: int) -> bool:
    """"why does my mug always have water spots": a thing has something, nobody wants it
    ("could I have", "we have to have", and an imperative "have it sent" do); "I have a pile
    of handouts to sort": the speaker has it ("can I have a pen" asks)."""
    before = set(tokens[:i])
    owned = i > 0 and tokens[i - 1] in ("i", "we") and (i < 2 or tokens[i - 2] not in _ASKING) and \
        tokens[i + 1:i + 2] in (["a"], ["an"], ["some"], ["loads"], ["lots"], ["plenty"])
    return tokens[i] == "have" and (owned or (bool(before & _COMPLAINING) and not before & _HAVERS))


_COMPLAINING = L._w("why does do did always never usually still")
_ABLE = L._w("can could will would")
_MINDING = L._w("know knows knew think thinks reckon guess suppose believe mean wonder hope")
_HAVERS = REQUESTER_SUBJECTS | L._w("you u anyone anybody someone somebody")
_ASKING = L._w("can could may might would shall should do")


def _noun_use(tokens: list[str], i: int, nouns: frozenset[str] = frozenset()) -> bool:
    """"the watering can", "the clean shirt", "the tape measure", "the locker lock": a
    verb-looking word inside a name of this site, or right after a determiner."""
    if tokens[i + 1:i + 2] == ["of"]:
        return True  # "the third set of notes"
    if i and (tokens[i - 1], tokens[i]) in glosses.GLOSSES:
        return True  # "put the memory stick away": a name people use for a thing here
    if tokens[i].endswith("ing") and i + 1 < len(tokens) and tokens[i + 1] not in PARTICLES \
            and _compound(tokens[i], tokens[i + 1]):  # (not "wants throwing away": no noun)
        return True  # "chopping board's done drying": a noun WordNet knows, not "chop"
    prev = tokens[i - 1] if i > 0 else ""
    if f"{tokens[i]} {(tokens[i + 1:i + 2] or [''])[0]}" in nouns:
        return True  # "paint tube and brush onto the easel": the paint tube
    if i + 1 < len(tokens) and tokens[i + 1] in SOURCE_PREPS and i + 2 < len(tokens) and \
            tokens[i + 2] in L.DETERMINERS | L.REQUESTER_WORDS and tokens[i] not in L.TRANSPORT_VERBS \
            and tokens[i] not in L.SKILL_WORDS and wordnet.knows(tokens[i]):
        return True  # "water from the minibar please": what comes from there, no watering
    if tokens[i] in nouns and (prev in L.DETERMINERS or prev in nouns or prev in L.PREPS
                               or prev in ("any", "no", "more")):  # "drop it at returns"
        return True
    if prev in L.DETERMINERS and tokens[i] in _DESCRIBING_SKILLS and tokens[i + 1:i + 2] and \
            tokens[i + 1].isalpha() and tokens[i + 1] not in STOP | L.PREPS and \
            wordnet.knows(tokens[i + 1]):
        return True  # "for the open day display", "asked for a clean glass": describing, no action
    if tokens[i + 1:i + 2] in ([],) or tokens[i + 1] in _AFTER_NOUN:
        # a phrase ends here: "the big heavy pack", "my memory stick, it's...": its head, no verb
        j = i - 1
        while j > 0 and tokens[j] in L.DESCRIBING:
            j -= 1
        if j < i - 1 and tokens[j] in L.DETERMINERS and wordnet.knows(tokens[i]):
            return True
        modifier = tokens[i - 1] if i > 1 else ""
        if i > 1 and tokens[i - 2] in L.DETERMINERS and modifier.isalpha() and \
                modifier not in L.LOOKS | STOP | _LIGHT and (
                    wordnet.knows(modifier) or wordnet.knows(modifier, "adj") or modifier in nouns) \
                and _a_thing(tokens[i], nouns) and wordnet.knows(tokens[i]):
            return True
    return i > 0 and tokens[i - 1] in L.DETERMINERS | {"of"} and tokens[i] not in L.SKILL_WORDS


def _compound(first: str, second: str) -> bool:
    db = wordnet.default()
    return db is not None and bool(db.synsets(f"{first} {second}"))
