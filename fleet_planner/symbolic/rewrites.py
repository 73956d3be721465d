"""Ways of saying a request that are rewritten into its plain form before the clauses are read
(clauses.views): "make the wine glass sparkle" (polish it), "mixing colours, palette over to the
easel" (what the speaker is busy with asks for nothing), "..., polish please" (polish it), "send
the tape up here" (to me), "the one by the engine needs" (a person there), "Extinguisher to the
bay. The big fan as well." (one request), "the kid in seat too" (seat two, as a speech recogniser
mishears it).
"""

from __future__ import annotations

from . import lexicon as L
from . import wordnet
from .parse import HARD_BREAKS
from .words import NEED_WORDS, STOP, VERB_LEAD


def restated(toks: list[str], skills: set[str]) -> list[str]:
    """The rewrites that need no site nouns, in the order they build on each other."""
    toks = here_to_me(implied_it(made(busy_with(recipient_last(away_with(each_one(toks))))), skills))
    # "the one by the engine needs the radio": someone standing there
    return ["person" if t == "one" and toks[i - 1:i] == ["the"] and toks[i + 1:i + 2] and
            toks[i + 1] in _AT_ONE and any(w in NEED_WORDS for w in toks[i + 2:i + 8]) else t
            for i, t in enumerate(toks)]


_EACH = L._w("each every")
_SUBJECT_NEXT = L._w("should must can could will would needs need goes go has have is are")
_INTO = L._w("in into onto on to")


def each_one(toks: list[str]) -> list[str]:
    """"each one should go to the sink", "put each of them away": they, them (only as a verb's
    subject or object; "the plate, the mug and the knife, each one." stays a list's end)."""
    out: list[str] = []
    i = 0
    while i < len(toks):
        n = 3 if toks[i] in _EACH and toks[i + 1:i + 3] == ["of", "them"] else \
            2 if toks[i] in _EACH and toks[i + 1:i + 2] == ["one"] and toks[i + 2:i + 3] != ["of"] else 0
        subject = n and toks[i + n:i + n + 1] and toks[i + n] in _SUBJECT_NEXT
        moved = n and out and L.verb_stem(out[-1]) in L.TRANSPORT_VERBS
        if subject or moved:
            out.append("they" if subject else "them")
            i += n
        else:
            out.append(toks[i])
            i += 1
    return out


def away_with(toks: list[str]) -> list[str]:
    """"..., into the sink with them": put them into the sink."""
    for i, t in enumerate(toks):
        if t in _INTO and (i == 0 or toks[i - 1] in HARD_BREAKS | {","}):
            end = next((j for j in range(i + 1, len(toks)) if toks[j] in HARD_BREAKS | {","}), len(toks))
            if end - i >= 4 and toks[end - 2] == "with" and toks[end - 1] in ("them", "it"):
                return [*toks[:i], "put", toks[end - 1], *toks[i:end - 2], *toks[end:]]
    return toks


_RECIPIENTS = L._w("me us him her them")


def recipient_last(toks: list[str]) -> list[str]:
    """"you can bring to me the cup" (the order of many languages): "bring the cup to me"."""
    for i, t in enumerate(toks[:-3]):
        if L.verb_stem(t) in L.TRANSPORT_VERBS and toks[i + 1] == "to" and toks[i + 2] in _RECIPIENTS \
                and toks[i + 3] in L.DETERMINERS:
            end = next((j for j in range(i + 4, len(toks)) if toks[j] in HARD_BREAKS | {",", "please"}
                        or toks[j] in L.PREPS), len(toks))
            return [*toks[:i + 1], *toks[i + 3:end], "to", toks[i + 2], *toks[end:]]
    return toks


# "make the wine glass sparkle", "make it nice and shiny", "make the flask brilliant" (French
# brillant): the action that brings the thing to that state
_MADE = {**dict.fromkeys(L._w("shiny shine shining sparkle sparkling sparkly gleam gleaming glossy "
                              "polished brilliant"), "polish"),
         **dict.fromkeys(L._w("clean spotless"), "clean"), "open": "open", "folded": "fold"}
_INTENSIFIERS = L._w("nice and all really so very properly")
_MADE_STOPS = L._w(", please sure that is are was be")  # "make sure the cup is clean": no causative


def made(toks: list[str]) -> list[str]:
    """"make X <state>": the verb of that state done to X ("polish the wine glass")."""
    for i, t in enumerate(toks):
        if t not in ("make", "get") or (i and toks[i - 1] not in VERB_LEAD and toks[i - 1] not in ".,;!?"):
            continue
        j = i + 1
        while j < len(toks) and toks[j] not in HARD_BREAKS and toks[j] not in _MADE_STOPS:
            if toks[j] in _MADE and j > i + 1:
                k = j
                while k > i + 1 and toks[k - 1] in _INTENSIFIERS:  # "nice and shiny", "all clean"
                    k -= 1
                if toks[i + 1:k] in (["it"], ["them"]):
                    return toks  # "make it shine": the clause reads that verb already
                return [*toks[:i], _MADE[toks[j]], *toks[i + 1:k], *toks[j + 1:]]
            j += 1
    return toks


_AT_ONE = L._w("by at in on near beside over")
_HERE_LEADS = L._w("up over down back right")


def here_to_me(toks: list[str]) -> list[str]:
    """"send the tape up here": to where the one asking is, whatever the transport verb (not
    "it's here", not "from here")."""
    out: list[str] = []
    for i, t in enumerate(toks):
        out.append(t)
        if t != "here" or (i + 1 < len(toks) and toks[i + 1] not in _ENDS_REQUEST):
            continue
        k = len(out) - 2
        while k >= 0 and out[k] in _HERE_LEADS:
            k -= 1
        start = max((j for j in range(k + 1) if out[j] in HARD_BREAKS | {","}), default=-1)
        verbs = [L.verb_stem(w) for w in out[start + 1:k + 1]]
        if k >= 0 and out[k] not in L.PREPS | _FINITE and any(v in L.TRANSPORT_VERBS for v in verbs) \
                and not any(v in L.TO_REQUESTER_VERBS for v in verbs):
            out[k + 1:] = ["to", "me"]
    return out


_ENDS_REQUEST = frozenset({".", "!", "?", ",", "please", "pls", "now", "thanks", "thank", "asap", "quickly"})


def implied_it(toks: list[str], skills: set[str]) -> list[str]:
    """"The wine glass has fingers on it, polish please": a skill verb said with no object after
    a clause that named one does it to that ("polish it please")."""
    out = list(toks)
    for i in range(len(toks) - 1, 0, -1):
        t = toks[i]
        if (t in L.SKILL_WORDS or t in skills) and toks[i - 1] in (",", ".", ";", "please", "pls") and (
                i + 1 == len(toks) or toks[i + 1] in _ENDS_REQUEST) and any(
                w not in STOP and w.isalpha() for w in toks[:i - 1]):
            out.insert(i + 1, "it")
    return out


_DONE = L._w("done finished over")
_BUSY_AT = L._w("on at in by")
_FINITE = L._w("is are was were has have")  # "chopping board's done drying": a noun, its verb


def busy_with(toks: list[str]) -> list[str]:
    """"mixing colours, palette over to the easel", "finished reading, put the novel back",
    "sowing's done, the seed packet back to the shed": what the speaker is doing or has done,
    said first and set off by a comma, asks for nothing; the request is what follows."""
    if "," not in toks:
        return toks
    comma = toks.index(",")
    head, rest = toks[:comma], toks[comma + 1:]
    first = head[0] if head else ""
    busy = first.endswith("ing") and len(first) > 5 and wordnet.knows(first, "verb") and \
        L.verb_stem(first) not in L.TRANSPORT_VERBS and not set(head) & (L.POLITE - {"to"} | _FINITE)
    done = (first in ("finished", "done") and head[1:2] and head[1].endswith("ing")) or (
        len(head) >= 2 and head[-1] in _DONE and head[0].endswith("ing"))
    if not ((busy or done) and rest) or any(t in HARD_BREAKS for t in head):
        return toks
    # where they are busy is where they are: "dressing a wound on the ward, could use some gauze"
    at = next((i for i, t in enumerate(head) if t in _BUSY_AT and i > 0), None)
    return (["i", "am", *head[at:], "."] if at is not None else []) + rest


def likewise(toks: list[str], nouns: frozenset[str]) -> list[str]:
    """"Extinguisher to the engine bay. The big fan as well.": a sentence of things alone, then
    "as well" or "too", gets what the sentence before asked: one clause, "... and the big fan"."""
    out = list(toks)
    for i in range(len(out) - 1, 0, -1):
        end = 2 if out[i - 1:i + 1] == ["as", "well"] else 1 if out[i] in ("too", "also") else 0
        if not end or (i + 1 < len(out) and out[i + 1] not in HARD_BREAKS):
            continue
        start = i - end
        while start >= 0 and out[start] not in HARD_BREAKS:
            start -= 1
        said = out[start + 1:i - end + 1]
        if start > 0 and out[start] == "." and said and all(
                w in nouns or w in L.DETERMINERS or w in L.DESCRIBING or w.isdigit() or w in ("and", ",")
                for w in said) and any(w in nouns for w in said):
            out[start:i + 1] = ["and", *said]
    return out


# numbers a speech recogniser writes as their homophones: "give it to the kid in seat too"
_SPOKEN_NUMBERS = {"too": "2", "to": "2", "for": "4", "fore": "4", "won": "1"}
_AFTER_NUMBER = HARD_BREAKS | L._w(", please thanks thank cheers now")


def spoken_numbers(toks: list[str], numbered: set[tuple[str, str]]) -> list[str]:
    """"seat too" is seat 2 where this site numbers its seats (a name ending in _2) and nothing
    follows the word in its clause; "bring the cup too" (no numbered cup) keeps its "too"."""
    return [_SPOKEN_NUMBERS[t] if t in _SPOKEN_NUMBERS and i and
            (toks[i - 1], _SPOKEN_NUMBERS[t]) in numbered and
            (i + 1 == len(toks) or toks[i + 1] in _AFTER_NUMBER) else t for i, t in enumerate(toks)]
