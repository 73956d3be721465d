"""Words people use for things that neither the site's names nor WordNet give: brand names used
for the kind ("the Sharpie", "a Band-Aid", "the Swingline"), trade and regional slang ("my lid" is
a firefighter's helmet, "the flathead" a screwdriver, "the RF gun" a barcode scanner, "the
worktop" a kitchen counter), and the false friends and calques of people writing English as a
second language or through a translator app ("the roman" is a novel in French, German and
Russian, "l'addition" the bill, "the partition" sheet music, "a ventilator" a fan, "the
morning mantle" a dressing gown, German Morgenmantel).

Goal inference reads a phrase through these glosses only when the phrase as written names nothing
on the site (a site that has a palette, a card or a glass keeps them), and takes a gloss only
when its meaning names an object outright (clauses.Scorer.rank). The lists are written from
general knowledge of the trades and languages a fleet meets (offices, kitchens and restaurants,
hospitals and labs, schools, hotels, warehouses, workshops, gardens, stages, fire stations;
French, German, Spanish, Italian, Portuguese, Dutch, Russian, Polish), not from a task set.
"""

from __future__ import annotations

# the words as tokens (lexicon.tokens: "RF-gun" is "rf gun") -> the English words they can mean,
# each tried on its own
_BRANDS = {
    "sharpie": ("marker",), "expo": ("marker",), "stabilo": ("marker",), "biro": ("pen",),
    "bic": ("pen",), "post it": ("sticky note",), "postit": ("sticky note",),
    "swingline": ("stapler",), "rexel": ("stapler",), "tippex": ("correction fluid",),
    "sellotape": ("tape",), "scotch tape": ("tape",), "gaffa": ("tape",), "pritt": ("glue",),
    "kleenex": ("tissue",), "band aid": ("bandage",), "bandaid": ("bandage",),
    "elastoplast": ("bandage",), "jcloth": ("rag",), "j cloth": ("rag",), "chux": ("rag",),
    "thermos": ("vacuum flask",), "evian": ("water bottle",), "perrier": ("water bottle",),
    "volvic": ("water bottle",), "fiji": ("water bottle",), "dasani": ("water bottle",),
    "aquafina": ("water bottle",), "tupperware": ("container",), "ziploc": ("bag",),
    "ziplock": ("bag",), "hoover": ("vacuum",), "dyson": ("vacuum",), "macbook": ("laptop",),
    "thinkpad": ("laptop",), "chromebook": ("laptop",), "dell": ("laptop",), "lenovo": ("laptop",),
    "asus": ("laptop",), "acer": ("laptop",), "iphone": ("phone",), "samsonite": ("suitcase",),
    "rimowa": ("suitcase",),
    "steinway": ("piano",), "bosendorfer": ("piano",), "strad": ("violin",),
    "stradivarius": ("violin",), "phillips": ("screwdriver",), "leatherman": ("multitool",),
    "maglite": ("flashlight",), "zippo": ("lighter",), "wd40": ("oil can",), "wd 40": ("oil can",),
    "dewalt": ("drill",), "makita": ("drill",), "ryobi": ("drill",), "epipen": ("syringe",),
    "motorola": ("radio",), "xerox": ("printer",), "dymo": ("label maker",),
    "gilson": ("pipette",), "eppendorf": ("tube",), "pyrex": ("beaker", "dish"),
    "kindle": ("reader",),
}
_SLANG = {
    # fire station, workshop, warehouse
    "lid": ("helmet",), "bone dome": ("helmet",), "flathead": ("screwdriver",),
    "flat head": ("screwdriver",), "slotted": ("screwdriver",), "shifter": ("wrench",),
    "crescent": ("wrench",), "multigrips": ("pliers",), "mole grips": ("pliers",),
    "vice grips": ("pliers",), "rf gun": ("scanner",), "scan gun": ("scanner",),
    "barcode gun": ("scanner",), "scanner gun": ("scanner",), "barcode reader": ("scanner",),
    "skid": ("pallet",), "tote": ("bin", "container"), "oiler": ("oil can",),
    # kitchen and restaurant
    "worktop": ("counter",), "benchtop": ("counter",), "countertop": ("counter",),
    "hob": ("stove",), "tea towel": ("towel",), "dishcloth": ("rag",), "dish cloth": ("rag",),
    "serviettes": ("napkins",), "cheque": ("bill",), "check": ("bill",), "tab": ("bill",),
    "walk in": ("fridge",), "lowboy": ("fridge",), "dish pit": ("dish station", "sink"),
    "pot wash": ("dish station", "sink"), "plonge": ("dish station",),
    # garden
    "secateurs": ("shears",), "pruners": ("shears",), "loppers": ("shears",),
    "clippers": ("shears",), "snips": ("shears",), "potting mix": ("compost",),
    "potting soil": ("compost",), "grow bag": ("compost sack",), "watering pot": ("watering can",),
    # hospital and lab
    "dressing": ("bandage",), "gauze": ("bandage",), "plaster": ("bandage",),
    "cannula": ("syringe",), "jab": ("syringe",), "meds": ("medicine",), "pills": ("medicine",),
    "tablets": ("medicine",), "o2": ("oxygen tank",), "bloods": ("blood sample",),
    "specimen": ("sample",), "temp gun": ("thermometer",), "temp probe": ("thermometer",),
    "nitriles": ("gloves",), "nitrile": ("gloves",), "latex": ("gloves",),
    # office, school, library, hotel, stage, studio
    "memory stick": ("usb drive",), "thumb drive": ("usb drive",), "thumbdrive": ("usb drive",),
    "pen drive": ("usb drive",), "pendrive": ("usb drive",), "flash drive": ("usb drive",),
    "data stick": ("usb drive",), "jump drive": ("usb drive",), "usb stick": ("usb drive",),
    "clicker": ("remote",), "zapper": ("remote", "scanner"), "doofer": ("remote",),
    "copier": ("printer",), "photocopier": ("printer",), "printouts": ("documents",),
    "printout": ("documents",), "a4": ("paper ream",),
    "copy paper": ("paper ream",), "printer paper": ("paper ream",), "cartridge": ("toner",),
    "hardback": ("book",), "paperback": ("novel", "book"), "tome": ("book",), "mag": ("magazine",),
    "dressing gown": ("bathrobe",), "housecoat": ("bathrobe",), "robe": ("bathrobe",),
    "room key": ("key card",), "luggage": ("suitcase",), "dots": ("sheet music",),
    "charts": ("sheet music",), "chart": ("sheet music",), "parts": ("sheet music",),
    "score": ("sheet music",), "fiddle": ("violin",), "mixing tray": ("palette",),
    "paints": ("paint tube",), "oils": ("paint tube",), "acrylics": ("paint tube",),
}
_FALSE_FRIENDS = {
    # reading and music
    "roman": ("novel",), "romance": ("novel",), "partition": ("sheet music", "score"),
    "partitura": ("sheet music", "score"), "partitur": ("sheet music", "score"),
    # office and school
    "block": ("notepad",), "bloc": ("notepad",), "carpet": ("folder",), "carpeta": ("folder",),
    "cartella": ("folder",), "map": ("folder",), "mappe": ("folder",), "classeur": ("binder",),
    "ordner": ("binder",), "agenda": ("diary", "planner"), "stylo": ("pen",), "kuli": ("pen",),
    "crayon": ("pencil",), "gomme": ("eraser",), "goma": ("eraser",), "gum": ("eraser",),
    "rubber": ("eraser",), "scotch": ("tape",), "tesa": ("tape",), "tixo": ("tape",),
    "trombone": ("paper clip",), "etiquette": ("label",), "bureau": ("desk", "office"),
    "beamer": ("projector",), "handy": ("phone",), "portable": ("phone", "laptop"),
    "notebook": ("laptop",), "ordinateur": ("computer",), "ordenador": ("computer",),
    "ordinator": ("computer",), "heft": ("notebook",), "lineal": ("ruler",), "feutre": ("marker",),
    "filzstift": ("marker",), "pile": ("battery",), "akku": ("battery",), "accumulator": ("battery",),
    "balance": ("scale",), "badge": ("keycard",),
    # kitchen and restaurant
    "addition": ("bill",), "account": ("bill",), "cuenta": ("bill",), "conto": ("bill",),
    "card": ("menu",), "carte": ("menu",), "carta": ("menu",),
    "bocal": ("jar",), "casserole": ("saucepan",), "couvert": ("cutlery",), "couverts": ("cutlery",),
    "serviette": ("napkin", "towel"), "frigo": ("fridge",), "tablet": ("tray",),
    "tablett": ("tray",), "recipient": ("container",), "bidon": ("can",),
    "mantel": ("tablecloth", "coat"), "nappe": ("tablecloth",),
    # hotel and clothes
    "mantle": ("robe", "coat"), "manteau": ("coat",), "peignoir": ("bathrobe",),
    "plaid": ("blanket",), "drap": ("sheet",), "linge": ("towel", "laundry"), "blouse": ("lab coat",),
    "valise": ("suitcase",), "koffer": ("suitcase",),
    # hospital and lab
    "recipe": ("prescription",), "ricetta": ("prescription",), "rezept": ("prescription",),
    "injection": ("syringe",), "seringue": ("syringe",), "pansement": ("bandage",),
    "compress": ("gauze",), "ampoule": ("bulb",), "flacon": ("bottle", "vial"),
    # tools, workshop, garden, warehouse, fire station
    "screwer": ("screwdriver",), "schrauber": ("screwdriver",),
    "meter": ("tape measure",), "pistol": ("gun",), "pinceau": ("brush",), "pince": ("pliers",),
    "colour": ("paint",), "color": ("paint",), "toile": ("canvas",), "chevalet": ("easel",),
    "earth": ("soil",), "engrais": ("fertilizer",),
    "palette": ("pallet",), "packet": ("parcel",), "paket": ("parcel",), "colis": ("parcel",),
    "kiste": ("crate",), "caisse": ("crate", "box"), "transpalette": ("pallet jack",),
    "caddie": ("trolley",), "caddy": ("trolley",), "ventilator": ("fan",), "ventilador": ("fan",),
    "lance": ("hose",), "tuyau": ("hose",), "bombona": ("cylinder",), "magazine": ("storeroom",),
    "magazzino": ("storeroom",), "cave": ("cellar",),
    # words built the way another language builds them
    "tasse": ("cup", "mug"), "plan of work": ("counter",), "plan de travail": ("counter",),
    "washbasin": ("sink",), "lavabo": ("sink",), "basin": ("sink",),
    "washing place": ("dish station", "sink"), "washing up": ("dish station", "sink"),
    "earth ball": ("globe",), "world ball": ("globe",),
    "fever measurer": ("thermometer",), "fever meter": ("thermometer",), "screw turner": ("screwdriver",),
    "screw puller": ("screwdriver",), "stapling machine": ("stapler",), "clamp machine": ("stapler",),
    "notes paper": ("sheet music",), "stand for notes": ("music stand",), "note stand": ("music stand",),
}
_LINKS = ("of", "for", "de")  # "plan of work" reaches a phrase as "plan work" (spans drop "of")
GLOSSES: dict[tuple[str, ...], tuple[str, ...]] = {
    tuple(w for w in k.split() if w not in _LINKS or not drop): v
    for table in (_BRANDS, _SLANG, _FALSE_FRIENDS) for k, v in table.items() for drop in (False, True)}
_LONGEST = max(len(k) for k in GLOSSES)


def glossed(words: list[str]) -> list[tuple[list[str], tuple[str, ...]]]:
    """The phrase read with each glossed word or words in it replaced by each of its meanings
    (longer first: "barcode gun" before any gloss of "gun"), with the words replaced; none when
    nothing is glossed."""
    out: list[tuple[list[str], tuple[str, ...]]] = []
    for n in range(_LONGEST, 0, -1):
        for k in range(len(words) - n + 1):
            key = tuple(words[k:k + n])
            for meaning in GLOSSES.get(key, ()):
                out.append(([*words[:k], *meaning.split(), *words[k + n:]], key))
    return out
