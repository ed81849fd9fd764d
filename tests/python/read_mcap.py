"""Reads foresight MCAP logs with the mcap package; prints one JSON summary per file."""
import json
import sys
from collections import Counter

from mcap.reader import make_reader

for path in sys.argv[1:]:
    topics = Counter()
    schemas = {}
    labels = []
    plan_costs = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        for schema, channel, message in reader.iter_messages():
            topics[channel.topic] += 1
            schemas[channel.topic] = [schema.encoding, channel.message_encoding,
                                      json.loads(schema.data).get("title")]
            body = json.loads(message.data)
            if channel.topic == "/label":
                labels.append([body["id"]["env_id"], body["id"]["state_id"], body["label"]])
            if channel.topic == "/plan":
                plan_costs.append(body["cost"])
    print(json.dumps({
        "path": path, "profile": header.profile, "topics": topics, "schemas": schemas,
        "labels": labels, "plan_cost_sum": sum(plan_costs),
    }))
