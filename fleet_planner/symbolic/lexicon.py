"""Word lists for grounding task text: verbs, prepositions, skill words, quantifiers."""

from __future__ import annotations

import re


def _w(text: str) -> frozenset[str]:
    return frozenset(text.split())


# Verbs that move an object somewhere.
TRANSPORT_VERBS = _w("""
put place set move bring take carry deliver transfer transport send return fetch get grab retrieve
hand give pass drop leave load unload stack store relocate shift collect gather dump throw toss
pick lay position ferry haul drag lift remove clear tidy dispose discard bin empty
""")
# Transport verbs whose default destination is the requester ("bring it", "fetch me the cup").
TO_REQUESTER_VERBS = _w("bring fetch get grab hand give pass deliver retrieve return")
# The words that mean a derived form of a name word: "dripped" ~ drip, "chem" ~ chemistry.
DERIVED_SUFFIXES = ("ed", "ped", "ted", "ing", "ping", "er", "s", "es", "y")
# Verbs whose default destination is a bin-like place ("throw away the can").
DISPOSE_VERBS = _w("dump throw toss dispose discard bin trash chuck ditch")
BIN_WORDS = ("bin", "trash", "garbage", "waste", "recycling", "dustbin", "rubbish")

# Object skills by the words that ask for them.
SKILL_WORDS: dict[str, str] = {
    "wipe": "wipe", "clean": "wipe", "mop": "wipe", "scrub": "wipe", "dust": "wipe",
    "polish": "polish", "shine": "polish", "buff": "polish",
    "unlock": "unlock", "unscrew": "unscrew", "unwrap": "unwrap",
    "unpack": "unwrap", "unbox": "unwrap", "uncap": "unscrew",
    "fold": "foldsheet", "foldsheet": "foldsheet",
    "open": "open", "press": "press",
}
# Adjectives that imply a gating skill on the thing they describe ("the locked drawer").
STATE_SKILLS: dict[str, str] = {"locked": "unlock", "wrapped": "unwrap", "shrinkwrapped": "unwrap",
                               "screwed": "unscrew"}
# What is wrong with a thing, said as a complaint with no request, and the skill that puts it
# right: "the wine glass has water marks all over it" (polish), "the cap is far too tight".
MARK_WORDS = _w("marks marked fingerprints fingermarks smudges smudged smears smeared streaks "
                "streaky spots spotty dull tarnished cloudy")
DIRT_WORDS = MARK_WORDS | _w("dirty filthy grimy grubby mucky dusty dust crust crusty crusted sticky "
                             "greasy grease gunk stained stains")
TIGHT_WORDS = _w("tight stuck seized jammed")
# The part a gating skill removes, when a task names the part: "take the wrapping off".
PART_WORDS = {"unwrap": ("wrapping", "wrapper", "packaging", "wrap", "foil", "film", "packet"),
              "unscrew": ("cap", "lid", "top", "screw", "screws"), "unlock": ("lock", "padlock", "latch")}
# What a gating skill's object is usually called, when the text names the container instead.
SKILL_OBJECT_WORDS: dict[str, tuple[str, ...]] = {
    "unlock": ("lock", "padlock", "latch"), "unscrew": ("lid", "cap", "screw", "bolt"),
    "unwrap": ("wrapping", "wrapper", "package", "paper"),
}

DEST_PREPS = _w("to into onto on in at inside toward towards near beside by next for "
                "over under onto upon within")
SOURCE_PREPS = _w("from off behind out with")
PREPS = DEST_PREPS | SOURCE_PREPS
CLAUSE_BREAKS = frozenset({"then", "afterwards", "after", "finally", "also", "next"})

REQUESTER_WORDS = _w("me us myself ourselves")
USER_WORDS = _w("user person operator owner customer guest visitor patient him her")
PRONOUNS = _w("it them those these this that one ones")
PLURAL_QUANTIFIERS = _w("all each every both any")
# Nouns that name several things at once.
COLLECTIVE = _w("trash garbage litter rubbish dishes laundry toys waste clutter")
DETERMINERS = _w("the a an my your our his her their its some this that these those")
POLITE = _w("please kindly can could would will you robot robots i we need want like to "
            "go and help let's lets now just quickly carefully also")
# size and colour: no part of a name here ("the green can" is the watering can)
LOOKS = _w("small big little large tiny huge tall short long heavy red blue green yellow black "
           "white grey gray brown pink purple orange silver gold")
DESCRIBING = LOOKS | _w("light old new clean dirty spare empty full broken wooden metal plastic glass")
FILLER = _w("up down away back over again there here please now just too across along around round "
            "offstage onstage upstairs downstairs through yet")  # "shove the grand offstage into the wings"
# said, not meant: never an object phrase ("yo toss me...", "um so basically...", "...ok lol")
INTERJECTIONS = _w("yo hey hi hello hiya ok okay um umm uh uhh er erm hmm hmmm oh ah ahh lol omg "
                   "btw ugh yeah yep yup nope alright basically literally actually honestly "
                   "anyway anyways guys mate dude bro thx ty cheers")
ORDINALS = {"first": "1", "second": "2", "third": "3", "fourth": "4", "fifth": "5", "sixth": "6",
            "one": "1", "two": "2", "three": "3", "four": "4", "five": "5", "six": "6"}
# Words for a quantity or a batch of something: "a piece of chalk", "the second pile (of notes)"
PARTITIVES = _w("piece pieces bit bits pair couple bunch stack stacks pile piles sheet sheets lot "
                "lots set sets batch bundle copy copies")
# Verbs that report what was said or thought: the "that" after them opens no relative clause.
REPORTING = frozenset({"told", "said", "says", "say", "think", "thought", "know", "heard", "hear"})
CARDINALS = frozenset({"one", "two", "three", "four", "five", "six"})
OTHER_WORDS = frozenset({"other", "another"})

# Past forms a suffix rule cannot undo ("could the atlas be brought to me").
IRREGULAR = {"brought": "bring", "took": "take", "taken": "take", "gave": "give", "given": "give",
             "sent": "send", "threw": "throw", "thrown": "throw", "laid": "lay", "got": "get",
             "gotten": "get", "put": "put", "carried": "carry", "stored": "store", "moved": "move",
             "placed": "place", "returned": "return", "delivered": "deliver", "found": "find"}
CORRECTION = "_instead_"  # the token that a spoken self-correction becomes (see tokens())
_RUN_TOGETHER = {"gimme": "give me", "lemme": "let me", "wanna": "want to", "gonna": "going to",
                 "gotta": "got to"}
# Written shorthand for words ("->" is "to", "&" is "and") and titles whose dot ends no sentence.
_SHORTHAND = ((re.compile(r"\s*(?:->|=>|→)\s*"), " to "), (re.compile(r"\s*[&+]\s*"), " and "),
              # a dash between words sets a phrase apart: "the bag on the table - rubbish"
              (re.compile(r"\s+[-–—]+\s+"), " , "),
              # a ticket's label names nothing: "Ticket 4471: a spillage has been reported ..."
              (re.compile(r"^\s*(?:ticket|request|req|ref|case|job|work order)\s*(?:no\.?|#)?\s*\d+\s*[:.]?",
                          re.IGNORECASE), " "),
              (re.compile(r"\bplus\b", re.IGNORECASE), " and "),
              (re.compile(r"(?<=\w)\s+n\s+(?=[a-z])", re.IGNORECASE), " and "),  # "knife n plate"
              (re.compile(r"(?<![\w#'-])u(?![\w#'-])", re.IGNORECASE), "you"),  # "can u bring it"
              (re.compile(r"(?<![\w#-])b4(?![\w#-])", re.IGNORECASE), "before"),  # "wipe it b4 it drips"
              (re.compile(r"(?<![\w#-])'?em(?![\w#'-])", re.IGNORECASE), "them"),  # "need 'em scanned"
              # "there's a pack in the cupboard, can you sort it": deal with it, no sorting
              # ("can someone sort that before the audit": when, no sorting either)
              (re.compile(r"\bsort\s+(?:it|that|this)(?:\s+out)?(?=\s*(?:[.?!,;]|$|(?:before|by|asap|now|"
                          r"today|tonight|please|for|when|first|quickly|soon)\b))", re.IGNORECASE),
               "please"),
              # idioms for an action: "top up the shaker" refills it, "stick it on charge" charges it
              (re.compile(r"\btop(?:s|ped|ping)?\s+(?:it\s+|them\s+)?up\b", re.IGNORECASE), "refill"),
              # (not where the sentence sends it somewhere: "radio goes back to the gear room on charge")
              (re.compile(r"(^|[.?!]\s*)((?:(?!\bto\b)[^.?!])*?)\s+on\s+charge\b", re.IGNORECASE),
               r"\1\2 . charge it"),
              # an idiom for throwing away: "the bottle is rubbish, get rid of it"
              (re.compile(r"\b(?:get|gets|got|getting)\s+rid\s+of\b", re.IGNORECASE), "discard"),
              # "the printer's run dry": run out
              (re.compile(r"\b(run|ran|running|gone|going|went) dry\b", re.IGNORECASE), r"\1 out"),
              # voice typing: "beaker to in the sink" is beaker two (no "to" before a preposition)
              (re.compile(r"(?<=[a-z] )to(?= (?:in|on|into|onto|at|from)\b)", re.IGNORECASE), "two"),
              (re.compile(r"(?:^|(?<=\s))\d{1,2}\)(?=\s)"), " . "),  # "1) ... 2) ...": steps
              # "restock it: 1. a bandage, 2. a syringe": list numbers, no objects' numbers
              (re.compile(r"(?:^|(?<=[:;,]))\s*\d{1,2}\.(?=\s+[a-z])"), " "),
              (re.compile(r"\b(dr|mr|mrs|ms|st|prof)\.", re.IGNORECASE), r"\1"),
              # contractions typed without the apostrophe: "im at the easel", "wheres my key"
              (re.compile(r"\b(i)(m|ve)\b", re.IGNORECASE), r"\1 \2"),
              (re.compile(r"\b(where|what|there|that)s\b", re.IGNORECASE), r"\1 is"),
              (re.compile(r"\b(where|what|how|who)d\b", re.IGNORECASE), r"\1 did"),  # "whered i leave it"
              # spoken run-togethers: "gimme the wrench", "wanna grab me the tape"
              (re.compile(r"\b(?:gimme|lemme|wanna|gonna|gotta)\b", re.IGNORECASE),
               lambda m: _RUN_TOGETHER[m[0].lower()]),
              # "its in the wardrobe": it is (the possessive comes before a noun: "its lid")
              (re.compile(r"\bits(?= (?:in|on|at|under|behind|by|over|inside|still|not|just|gone|"
                          r"empty|full|there|here|done|ready|somewhere)\b)", re.IGNORECASE), "it is"),
              # "I can't get this jar open": a plea for help, so a need
              (re.compile(r"\b(i|we) (?:can ?not|could not|am unable to|are unable to) (get|find|open)\b",
                          re.IGNORECASE), r"please \2"),
              # "we could do with that big blower": a want
              (re.compile(r"\b(?:could|can) do with\b", re.IGNORECASE), " need "),
              # "put it in my hands", "into our hands": to the one asking
              (re.compile(r"\b(?:in|into)\s+(?:my|our)\s+(?:own\s+)?hands?\b", re.IGNORECASE), " to me "),
              # a correction said on the fly: what follows replaces the phrase before it
              (re.compile(r"(?:,\s*)?\b(?:no,? wait|wait,? no|no,? sorry|or rather|scratch that|"
                          r"actually no|no no)\b,?", re.IGNORECASE), f" {CORRECTION} "),
              (re.compile(r",?\s*(?:and )?while you(?:['’]?re| are) at it,?", re.IGNORECASE), " , also "),
              # "i mean" corrects what comes next, or (before a comma) what came before
              (re.compile(r"(?:,\s*)?\b(?:sorry,? )?i mean\b", re.IGNORECASE), f" {CORRECTION} "))
_POSITION = re.compile(r"\b(?:position|pos|spot|location|place)\s*(?:#|number|no\.?)?\s*(\d+)\b")
_USER = re.compile(r"\buser\s*#?\s*(\d+)\b")
_TOKEN = re.compile(r"_instead_|[a-z0-9_#]+|[,;.:()!?]")


def tokens(text: str) -> list[str]:
    """Lower-case words, with `position 3` and `user 2` joined into their names."""
    # "it's", "lid's seized": is; "the chef's knife": a possessive, dropped
    text = re.sub(r"\b(it|that|there|here|what|where|who|he|she)['’]s\b", r"\1 is", text.lower())
    text = re.sub(r"\b(we|you|they)['’]re\b", r"\1 are", text)  # "we're out of tape"
    # (typed without the apostrophe too: "i cant reach", "it isnt here")
    text = re.sub(r"\bcan['’]?t\b", "can not", re.sub(r"\bwon['’]?t\b", "will not", text))
    text = re.sub(r"\b(has|have|is|are|was|were|does|do|did|could|would|should)n['’]?t\b", r"\1 not",
                  text)  # "hasn't got": has not got
    text = re.sub(r"['’]s (seized|stuck|jammed|broken|empty|full|done|ready|gone|dead|locked|out|"
                  r"low|nearly|almost|all|still|not|just|really|so|too|very|completely|totally|"
                  r"always|never|missing|in|on|at|under|over|back)\b", r" is \1", text)
    # "the 3.5 kg carton": in grams, so no full stop ends a clause inside the number
    text = re.sub(r"\b(\d+)\.(\d+)\s*(kg|kilos?|kilograms?)\b",
                  lambda m: f"{round(float(m.group(1) + '.' + m.group(2)) * 1000)} g", text)
    text = re.sub(r"['’]s ([a-z]{3,}ing)\b", r" is \1", text)  # "my bow's squeaking", "the can's leaking"
    # "the orchid stays where it is": kept, no request (so not "where is it?")
    text = re.sub(r"\b(stays?|remains?)\s+(?:where\s+(?:it|they)\s+(?:is|are)|put|there)\b", r"\1", text)
    text = text.replace("'s ", " ").replace("’s ", " ")
    for pattern, repl in _SHORTHAND:
        text = pattern.sub(repl, text)
    text = _POSITION.sub(lambda m: f" position#{m.group(1)} ", text)
    text = _USER.sub(lambda m: f" user#{m.group(1)} ", text)
    # "beaker #2", "table no. 1": the number alone (names keep theirs: position#3, user#2)
    text = re.sub(r"(?<![a-z])#\s*(\d+)|\bno\.\s*(\d+)", lambda m: f" {m.group(1) or m.group(2)} ", text)
    return _TOKEN.findall(text)


def singular(word: str) -> str:
    if len(word) > 4 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 4 and word.endswith(("ches", "shes", "sses", "xes", "zes")):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not word.endswith(("ss", "us", "is")):
        return word[:-1]
    return word


def is_plural_word(word: str) -> bool:
    return word in COLLECTIVE or singular(word) != word


def verb_stem(word: str) -> str:
    """`wiping`, `wiped`, `wipes` -> `wipe` (good enough for the verb lists above)."""
    if word in IRREGULAR:
        return IRREGULAR[word]
    for suffix in ("ing", "ed", "es", "s"):
        if word.endswith(suffix) and len(word) - len(suffix) >= 3:
            stem = word[: -len(suffix)]
            for cand in (stem, stem + "e", stem[:-1] if stem[-1:] == stem[-2:-1] else stem):
                if cand in TRANSPORT_VERBS or cand in SKILL_WORDS:
                    return cand
    return word


def words_match(a: str, b: str) -> bool:
    """Same word up to plural, or a shared stem of at least five letters (shredding ~ shredder)."""
    a, b = singular(a), singular(b)
    if a == b:
        return True
    n = 0
    for x, y in zip(a, b, strict=False):
        if x != y:
            break
        n += 1
    return n >= 5
