"""Reads foresight Parquet shards with pyarrow; prints one JSON summary per file."""
import json
import sys

import pyarrow.parquet as pq

for path in sys.argv[1:]:
    table = pq.read_table(path)
    cols = table.to_pydict()
    print(json.dumps({
        "path": path,
        "rows": table.num_rows,
        "columns": table.column_names,
        "compression": pq.ParquetFile(path).metadata.row_group(0).column(0).compression,
        "env_id": cols["env_id"],
        "state_id": cols["state_id"],
        "label": cols["label"],
        "task_costs": cols["task_costs"],
        "nodes": [len(n) for n in cols["node_names"]],
    }))
