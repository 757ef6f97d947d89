"""Makes src/picture/fonts/NotoSansMonoCJKjp-odori.otf, the fallback font odori bundles.

Noto Sans Mono CJK JP (SIL OFL 1.1, from Debian's fonts-noto-cjk 1:20220127, face 5 of
NotoSansCJK-Regular.ttc) cut down to ASCII, Latin-1/Extended-A, general punctuation,
arrows, CJK symbols, kana, full-width forms and every character of JIS X 0208 rows 1-47
(the non-kanji rows and the 2,965 level-1 kanji), so that Japanese file and dance names
draw without any system font, in 1.7 MB. Characters outside it fall back to system fonts.

    apt-get download fonts-noto-cjk && dpkg-deb -x fonts-noto-cjk_*.deb x
    python3 -m venv v && v/bin/pip install fonttools && v/bin/python scripts/subset_font.py x
"""

import sys
from fontTools import subset
from fontTools.ttLib import TTCollection

root = sys.argv[1] if len(sys.argv) > 1 else "x"
font = TTCollection(f"{root}/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc").fonts[5]
chars = set(range(0x20, 0x7F)) | set(range(0xA0, 0x180)) | set(range(0x2000, 0x2070))
chars |= set(range(0x2190, 0x2200)) | set(range(0x3000, 0x3100)) | set(range(0xFF00, 0xFFF0))
chars |= {0x00D7, 0x00B0, 0x2212, 0x2026, 0x25A0, 0x25CF}
for row in range(0x21, 0x50):
    for cell in range(0x21, 0x7F):
        try:
            chars.add(ord(bytes([row + 0x80, cell + 0x80]).decode("euc_jp")))
        except UnicodeDecodeError:
            pass
options = subset.Options()
options.name_IDs = ["*"]
options.name_languages = ["*"]
options.layout_features = ["*"]
options.notdef_outline = True
options.hinting = False
subsetter = subset.Subsetter(options)
subsetter.populate(unicodes=chars)
subsetter.subset(font)
font.save("src/picture/fonts/NotoSansMonoCJKjp-odori.otf")
