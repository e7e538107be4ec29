stop_time: 0.3
description: café
