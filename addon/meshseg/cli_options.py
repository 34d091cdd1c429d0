"""The flags shared by `meshseg segment`, `evaluate` and `batch`: the segmentation level and the
Princeton-layout evaluation."""


def level_options(args):
    """--threshold T alone segments at T; without it the level is chosen automatically
    (segmentation level_thresholds); --levels N overrides either; --thesis runs SPEC 4.1 alone."""
    options = {}
    if args.threshold is not None:
        options.update(threshold=args.threshold, levels=1)
    if args.levels is not None:
        options["levels"] = args.levels
    if args.thesis:
        options["thesis_pipeline"] = True
    return options


def add_level_arguments(p):
    """--threshold, --levels and --thesis, their help from the C++ options."""
    from .segmentation import segmentation_option_defaults, segmentation_option_help

    defaults, help_of = segmentation_option_defaults(), segmentation_option_help()
    p.add_argument("--threshold", type=float,
                   help="fixed H threshold (lower = more segments; default: chosen automatically)")
    p.add_argument("--levels", type=int,
                   help=help_of["levels"].split("; default")[0] +
                   f" (default: {defaults['levels']}, or 1 with --threshold)")
    p.add_argument("--thesis", action="store_true", help=help_of["thesis_pipeline"])


def option_values(pairs):
    """NAME=VALUE strings (repeated --option flags; None for none) as a dict: integers where the
    value is one (the bindings refuse a float for an int option), else floats, else true/false
    as booleans, else the string."""
    options = {}
    for pair in pairs or []:
        name, value = pair.split("=", 1)
        try:
            options[name] = int(value)
        except ValueError:
            try:
                options[name] = float(value)
            except ValueError:
                options[name] = {"true": True, "false": False}.get(value.lower(), value)
    return options


def add_evaluate_arguments(p):
    """The flags of `evaluate` and `batch evaluate`: data, ids, model, levels, cache and output."""
    p.add_argument("--data", required=True, help="Princeton-layout folder (off/, seg/Benchmark/)")
    p.add_argument("--ids", help="model ids, e.g. 1-6,21-26 (default: all)")
    p.add_argument("--model", help="model file (default: the shipped model)")
    add_level_arguments(p)
    p.add_argument("--cache", help="feature cache folder (default: ~/.cache/meshseg/features)")
    p.add_argument("--out", required=True, help="folder for the predicted N.seg files")
