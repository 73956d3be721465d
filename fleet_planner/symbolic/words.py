"""The words of the span reading (spans.py): word lists (who a person is, what asks or needs,
which verbs move things, the prepositions of sources and destinations, the stop words), typo
correction against this site's names, and lexical matching of a phrase to a name.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from protocol import names as N

from . import lexicon as L
from . import wordnet

PERSON_WORDS = L._w("""
user users person people operator owner customer customers guest guests visitor patient him her she he
surgeon doctor nurse artist painter violinist soloist musician mechanic gardener chemist scientist
librarian lecturer teacher presenter speaker student students captain firefighter firefighters crew
worker workers supervisor boss manager waiter diner diners lady gentleman man woman flatmate colleague
chef cook technician engineer reader client friend team staff clerk receptionist director
kid kids child children guy guys couple pupil pupils family intern boy girl dad mum mom grandpa
grandma officer runner porter attendant physician bartender host hostess ladies men women resident
dr mr mrs ms miss prof sir madam someone somebody anyone anybody everyone everybody
""")
NEED_WORDS = L._w("need needs needed want wants wanted asks asked ask like waiting wait borrow "
                  "have forgot missing run lacks requires require read asking wanting needing "
                  "requesting requested requests looking short love see required reserved ordered booked")
# Words after which an action verb is a verb, not a noun ("please water the plants", "to heat";
# not "ugly water spots"): the start of a clause, politeness, a modal, a subject.
VERB_LEAD = L._w("please pls plz kindly can could would will you to and then just also now first "
                 "must should let lets let's i we robot someone somebody , . :")
REQUESTER_SUBJECTS = L._w("i we i'd i'm")
# Actions that are skills nobody here may have: a verb of this list with no robot skill of
# that name gives a skill goal, and feasibility answers LoSError (never a silent success).
ACTION_VERBS = L._w("""
water heat iron charge sterilize sterilise label scan weld tune repot refill stretch cook boil
paint sharpen cut wash rinse dry sew glue drill measure weigh print staple vacuum sweep feed
plug unplug fix repair assemble inspect test adjust calibrate mix stir pour fill seal lock tighten
loosen sort count cool freeze bake slice chop peel spray
""")
# Category words: a kind of thing, matched by the words of the names it covers.
CATEGORIES: dict[str, frozenset[str]] = {
    "trash": L._w("bottle bag can wrapper packaging carton box cup"),
    "garbage": L._w("bottle bag can wrapper packaging carton"),
    "rubbish": L._w("bottle bag can wrapper packaging carton"),
    "litter": L._w("bottle bag can wrapper"),
    "dishes": L._w("plate plates mug cup bowl glass"),
    "papers": L._w("documents document notes paper files"),
    "paperwork": L._w("documents document notes paper files"),
    "tools": L._w("wrench screwdriver hammer shears pliers"),
    "handout": L._w("notes note sheet sheets paper"),
    "handouts": L._w("notes note sheet sheets paper"),
    "supplies": L._w("bandage syringe gloves tape paper"),
    "floor": L._w("ground"),  # MultiPlan+ sites call the floor ws_ground
}
MORE_TRANSPORT = L._w("find distribute ship rush file reshelve return lay hang roll serve go goes "
                      "belong belongs swap switch exchange stick pop chuck shove stash pull push "
                      "wheel slide hoist fly walk pack unpack stow deposit park post keep shelve twist "
                      "swing bring")
SPILL_WORDS = L._w("spill spilled spilt spillage stain drip mess puddle")
LOCK_WORDS = L._w("lock padlock latch")
STOP = (L.DETERMINERS | L.PLURAL_QUANTIFIERS | L.FILLER | L.INTERJECTIONS | L.POLITE | L.PRONOUNS
        | L.REQUESTER_WORDS
        | L._w("am is are was were be been being should must has have had will would can could "
               "may might do does did not no yes if so asap stat pronto please pls thanks thank sorry mean "
               "think there here where what which who whose why how when it's its i'd i'll i'm "
               "right away today tonight already still soon fresh new spare some any one"
               " m ve ll re d t"))  # the split contractions of "i'm", "we've", "i'll", "don't"
SOURCE_PREPS = L._w("from off out behind")
DEST_PREPS = L._w("to into onto on in at inside toward towards near beside by next for under "
                  "over upon within")
AT_PREPS = L._w("at in on by near beside next inside")  # "the crew at the engine"
OBJECT_PREPS = L._w("for of with")  # "waiting for her violin", "a tube of paint"
PARTICLES = L._w("out up down away back off over")
# Words for any thing: "the conical glass thing", "the gadget that clips pages together".
GENERIC = L._w("thing things something anything stuff gadget gizmo device contraption thingy "
               "doohickey whatsit thingamajig widget item object")


def name_words(name: str) -> list[str]:
    stem = re.sub(r"^(obj|ws|ro)_", "", name)
    out: list[str] = []
    for part in re.split(r"[_\-.#\s]+", stem):
        out += [w for w in re.split(r"(\d+)", part) if w and w not in ("to", "of", "the", "and")]
    return out


def is_spill(name: str) -> bool:
    """A spill, a stain, a mess: wiped, never carried, never "a thing"."""
    return any(w in SPILL_WORDS for w in name_words(name))


def _edit1(a: str, b: str) -> bool:
    """One insertion, deletion, substitution or swap apart."""
    if abs(len(a) - len(b)) > 1 or a == b:
        return False
    if len(a) == len(b):
        diff = [i for i in range(len(a)) if a[i] != b[i]]
        return len(diff) == 1 or (len(diff) == 2 and diff[1] == diff[0] + 1
                                  and a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]])
    short, long_ = (a, b) if len(a) < len(b) else (b, a)
    return any(long_[:i] + long_[i + 1:] == short for i in range(len(long_)))


def correct(tokens: list[str], known: set[str], targets: set[str],
            is_noun: Callable[[str], bool] = lambda _: False) -> list[str]:
    """Typos one edit away from a word of this site's names or a verb ("dinning", "pollish");
    short words, known words, plurals of known words and dictionary nouns ("score", not a
    misspelt "store") are left alone."""
    out = []
    for tok in tokens:
        if (len(tok) >= 5 and tok not in known and L.singular(tok) not in known
                and not N.is_object(tok) and "#" not in tok and not is_noun(tok)):
            fix = next((v for v in sorted(targets) if len(v) >= 4 and _edit1(tok, v)), None)
            tok = fix or tok
        out.append(tok)
    return out


def _initials(name: str) -> str:
    words = [w for w in name_words(name) if not w.isdigit()]
    return "".join(w[0] for w in words) if len(words) >= 2 else ""


def _word_match(a: str, b: str) -> float:
    """1 for the same word up to plural or stem, 0.8 for a compound ending in it
    ("paintbrush" ~ brush; "backstage" still prefers ws_backstage to ws_stage)."""
    if L.words_match(a, b):
        return 1.0
    if len(b) >= 4 and a.startswith(b) and a[len(b):] in L.DERIVED_SUFFIXES:
        return 0.9  # "dripped" ~ drip
    if len(a) >= 4 and len(b) > len(a) + 2 and b.startswith(a):
        return 0.9  # "chem book" ~ chemistry book
    if len(b) >= 4 and len(a) > len(b) + 2 and a.endswith(b):
        return 0.8
    # a clipped word: "the scope" for the microscope, whose "micro" is no word of its own (the
    # driver is no screwdriver, the board no cupboard: compounds of two words)
    clipped = len(a) >= 5 and len(b) > len(a) + 2 and b.endswith(a)
    return 0.7 if clipped and wordnet.default() is not None and not wordnet.is_word(b[:-len(a)]) else 0.0


def lexical(words: list[str], name: str) -> float:
    """Shared words (digits decisive when the phrase has some), initials, category members."""
    target = name_words(name)
    digits = {w for w in words if w.isdigit()}
    have = {w for w in target if w.isdigit()}
    if digits and have and not digits & have:
        return 0.0
    plain = [w for w in target if not w.isdigit()] if not digits else target
    plain = plain or target
    if not words or not plain:
        return 0.0
    # a describing word the name lacks says nothing against its head: "the green can" (not
    # "the purple flower": the flower pot's head is the pot)
    if words and target and (words[-1] == target[-1] or _word_match(words[-1], target[-1]) >= 0.7):
        words = [w for w in words if w not in L.LOOKS or w in target] or words
    hit_name = sum(max(_word_match(p, n) for p in words) for n in plain)
    hit_words = sum(max(_word_match(p, n) for n in plain) for p in words)
    score = 0.5 * hit_name / len(plain) + 0.5 * hit_words / len(words)
    if (ini := _initials(name)) and ini in words:
        score = max(score, 0.9)
    if len(plain) > 1 and "".join(plain) in {L.singular(w) for w in words}:
        score = max(score, 0.95)  # "the keycard": the key card
    for w in words:
        if w in CATEGORIES and any(n in CATEGORIES[w] for n in plain):
            score = max(score, 0.7)
    return score
