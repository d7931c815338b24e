from .options import main

raise SystemExit(main())
