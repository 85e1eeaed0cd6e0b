"""The API reference (`make api-docs`): pdoc over atoll, atoll.api, atoll.errors and atoll.notes,
into out/api/ (open out/api/index.html). atoll's names come from atoll.api on first use, which
pdoc does not follow: they are bound here first. Needs `pip install 'atoll[docs]'` (pdoc)."""

import sys

import atoll
import atoll.api

for name in atoll._API:
    setattr(atoll, name, getattr(atoll.api, name))

try:
    import pdoc
except ImportError:
    sys.exit("api-docs: pdoc is not installed: pip install 'atoll[docs]'")

out = sys.argv[1] if len(sys.argv) > 1 else "out/api"
pdoc.pdoc("atoll", "atoll.api", "atoll.errors", "atoll.notes", output_directory=__import__("pathlib").Path(out))
print(f"wrote {out}/index.html")
