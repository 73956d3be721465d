"""Words that people writing English as a second language (or through a translator app) use
with the meaning of a look-alike word at home: "the roman" is a novel (French, German, Russian
roman), "the addition" the bill (French l'addition), "the partition" sheet music, "a ventilator"
a fan, "the palette" a pallet (German, French), "the scotch" tape (French), "the morning mantle"
a dressing gown (German Morgenmantel).

Goal inference reads a phrase through these glosses only when the phrase as written names nothing
on the site (so a site that has a palette, a card or a glass keeps them). The list is the common
false friends and calques of the European languages most spoken by English learners (French,
German, Spanish, Italian, Portuguese, Dutch, Russian, Polish), for the things a robot fleet
handles; written from general knowledge of these languages, not from any task set.
"""

from __future__ import annotations

# word as written -> the English words it can mean (each tried on its own)
GLOSSES: dict[str, tuple[str, ...]] = {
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
    "card": ("menu",), "carte": ("menu",), "carta": ("menu",), "pot": ("jar",), "glass": ("jar",),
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
    "key": ("wrench", "spanner"), "screwer": ("screwdriver",), "schrauber": ("screwdriver",),
    "meter": ("tape measure",), "pistol": ("gun",), "pinceau": ("brush",), "pince": ("pliers",),
    "colour": ("paint",), "color": ("paint",), "toile": ("canvas",), "chevalet": ("easel",),
    "earth": ("soil",), "engrais": ("fertilizer",),
    "palette": ("pallet",), "packet": ("parcel",), "paket": ("parcel",), "colis": ("parcel",),
    "kiste": ("crate",), "caisse": ("crate", "box"), "transpalette": ("pallet jack",),
    "caddie": ("trolley",), "caddy": ("trolley",), "ventilator": ("fan",), "ventilador": ("fan",),
    "lance": ("hose",), "tuyau": ("hose",), "bombona": ("cylinder",), "magazine": ("storeroom",),
    "magazzino": ("storeroom",), "cave": ("cellar",),
}


def glossed(words: list[str]) -> list[list[str]]:
    """The phrase read with each false friend in it replaced by each of its meanings (a gloss of
    two words, "sheet music", replaces one); none when it has no false friend."""
    out: list[list[str]] = []
    for k, w in enumerate(words):
        for meaning in GLOSSES.get(w, ()):
            out.append([*words[:k], *meaning.split(), *words[k + 1:]])
    return out
