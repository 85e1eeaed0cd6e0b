"""`python -m atoll.gpu.probe`: exit 0 when a usable (Vulkan/Metal/D3D12) adapter exists."""

from __future__ import annotations

import sys

from ..errors import NoAdapterError
from .device import create_gpu


def main(argv: list[str]) -> int:
    try:
        gpu = create_gpu("auto")
    except NoAdapterError as e:
        if "--verbose" in argv:
            print(f"atoll: error: {e}", file=sys.stderr)
        return 2
    if "--verbose" in argv:
        i = gpu.info
        print(f"atoll: adapter {i['device']} ({i['adapter_type']}, {i['backend_type']})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
