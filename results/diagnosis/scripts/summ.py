import json,collections,sys
for f in sys.argv[1:]:
    rs=[json.loads(l) for l in open(f)]
    fired=[r for r in rs if r.get('perturbation_time') is not None]
    print(f"{f}: n={len(rs)} score {100*sum(r['score'] for r in rs)/len(rs):.1f} success {sum(r['success'] for r in rs)}/20 fired {len(fired)} {dict(collections.Counter(r['failure_class'] for r in rs))}")
